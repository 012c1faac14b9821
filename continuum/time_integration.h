#pragma once
// IDA for the coupling windows, driven through the SUNDIALS C interface: deal.II 9.4's
// SUNDIALS::IDA fixes the interval [initial_time, final_time] at construction and re-creates its
// IDA memory on every solve_dae(), so it cannot carry the BDF history from one window to the next.
// This driver keeps one IDA memory, advances it window by window with a stop time, and restarts
// it in place (IDAReInit) after a load jump. advance_to() keeps using deal.II's wrapper.
#include "continuum/parameters.h"

#include <deal.II/lac/trilinos_parallel_block_vector.h>

#include <functional>
#include <mpi.h>

namespace cellmech::continuum
{
  class WindowIntegrator
  {
  public:
    using VectorType = dealii::TrilinosWrappers::MPI::BlockVector;
    /// The DAE F(t, y, y') = 0 and its Newton systems; each returns 0, or < 0 on failure.
    struct Callbacks
    {
      std::function<int(double t, const VectorType &y, const VectorType &yp, VectorType &res)>
                                                                      residual;
      std::function<int(double t, const VectorType &y, double alpha)> setup_jacobian;
      std::function<int(const VectorType &rhs, VectorType &dst)>      solve_with_jacobian;
    };

    /// `differential`: 1 on the differential components (viscous strains), 0 on the algebraic
    /// ones; its layout is that of every state vector.
    WindowIntegrator(const TimeIntegrationParameters &parameters,
                     MPI_Comm                         comm,
                     const VectorType                &differential,
                     Callbacks                        callbacks);
    ~WindowIntegrator();
    WindowIntegrator(const WindowIntegrator &) = delete;
    WindowIntegrator &
    operator=(const WindowIntegrator &) = delete;

    /// Start (again) at t from the consistent state (y, yp): order 1, first step h0. The first
    /// call initialises IDA, later ones re-initialise it in place.
    void
    restart(double t, const VectorType &y, const VectorType &yp, double h0);
    /// Integrate up to t_out without stepping past it; y, yp: the state at t_out. Returns the
    /// steps taken. Throws std::runtime_error when IDA fails.
    unsigned long
    advance(double t_out, VectorType &y, VectorType &yp);

    /// Current time of the integrator (where the last advance stopped).
    double
    time() const
    {
      return t_current;
    }
    /// False before the first restart and after release_all(): the next window must restart.
    bool
    active() const;

    /// Frees the IDA memory of every integrator alive in the process (their BDF history is
    /// dropped; each restarts at its next window, as after a load jump). Called before a
    /// distributed triangulation is destroyed: deal.II 9.4's ~TriangulationBase empties every
    /// GrowingVectorMemory pool, in-use vectors included, and IDA's vectors are clones from
    /// that pool, so another solid's integrator would be left holding deleted vectors (deal.II's
    /// Debug build stopped at their release: "this vector has not actually been allocated by
    /// the same pool").
    static void
    release_all();

  private:
    void
    release();

    struct Sundials;
    TimeIntegrationParameters prm;
    MPI_Comm                  comm;
    VectorType                id;
    Callbacks                 callbacks;
    Sundials                 *sundials  = nullptr;
    double                    t_current = 0;
  };
} // namespace cellmech::continuum
