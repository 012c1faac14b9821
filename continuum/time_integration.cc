#include "continuum/time_integration.h"

#include "continuum/solid_state.h"
#include "continuum/solve_failure.h"

#include <deal.II/base/mpi.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/sundials/ida.h>
#include <deal.II/sundials/n_vector.h>

#include <ida/ida.h>
#include <ida/ida_ls.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include <cmath>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>

namespace cellmech::continuum
{
  using namespace dealii;

  // ====================================================================== WindowIntegrator
  struct WindowIntegrator::Sundials
  {
    SUNContext      context = nullptr;
    void           *ida     = nullptr;
    SUNLinearSolver solver  = nullptr;
    SUNMatrix       matrix  = nullptr;
  };

  namespace
  {
    using VectorType = WindowIntegrator::VectorType;

    const VectorType &
    unwrap(N_Vector v)
    {
      return *SUNDIALS::internal::unwrap_nvector_const<VectorType>(v);
    }
    VectorType &
    unwrap_mutable(N_Vector v)
    {
      return *SUNDIALS::internal::unwrap_nvector<VectorType>(v);
    }

    void
    check(const int status, const char *call)
    {
      if (status < 0)
        throw SolveFailure(std::string("continuum: ") + call + " failed with IDA flag " +
                           std::to_string(status));
    }

    // Every integrator alive in the process, for release_all().
    std::mutex live_mutex;
    std::set<WindowIntegrator *> &
    live_integrators()
    {
      static std::set<WindowIntegrator *> live;
      return live;
    }
  } // namespace

  WindowIntegrator::WindowIntegrator(const TimeIntegrationParameters &parameters,
                                     MPI_Comm                         c,
                                     const VectorType                &differential,
                                     Callbacks                        cb)
      : prm(parameters)
      , comm(c)
      , id(differential)
      , callbacks(std::move(cb))
      , sundials(new Sundials)
  {
    check(SUNContext_Create(&comm, &sundials->context), "SUNContext_Create");
    const std::lock_guard<std::mutex> lock(live_mutex);
    live_integrators().insert(this);
  }

  WindowIntegrator::~WindowIntegrator()
  {
    {
      const std::lock_guard<std::mutex> lock(live_mutex);
      live_integrators().erase(this);
    }
    release();
    SUNContext_Free(&sundials->context);
    delete sundials;
  }

  void
  WindowIntegrator::release()
  {
    if (sundials->ida)
      IDAFree(&sundials->ida);
    if (sundials->solver)
      SUNLinSolFreeEmpty(sundials->solver);
    if (sundials->matrix)
      SUNMatFreeEmpty(sundials->matrix);
    sundials->ida    = nullptr;
    sundials->solver = nullptr;
    sundials->matrix = nullptr;
  }

  bool
  WindowIntegrator::active() const
  {
    return sundials->ida != nullptr;
  }

  void
  WindowIntegrator::release_all()
  {
    const std::lock_guard<std::mutex> lock(live_mutex);
    for (WindowIntegrator *integrator : live_integrators())
      integrator->release();
  }

  void
  WindowIntegrator::restart(const double      t,
                            const VectorType &y,
                            const VectorType &yp,
                            const double      h0)
  {
    VectorType y0(y), yp0(yp);
    auto       y_view  = SUNDIALS::internal::make_nvector_view(y0, sundials->context);
    auto       yp_view = SUNDIALS::internal::make_nvector_view(yp0, sundials->context);
    t_current          = t;
    if (sundials->ida)
      {
        // In place: the memory, tolerances and linear solver stay; the history starts anew.
        check(IDAReInit(sundials->ida, t, y_view, yp_view), "IDAReInit");
        check(IDASetInitStep(sundials->ida, h0), "IDASetInitStep");
        return;
      }
    sundials->ida = IDACreate(sundials->context);
    auto residual = [](realtype tt, N_Vector yy, N_Vector yyp, N_Vector rr, void *data) -> int {
      auto &self = *static_cast<WindowIntegrator *>(data);
      return self.callbacks.residual(tt, unwrap(yy), unwrap(yyp), unwrap_mutable(rr));
    };
    check(IDAInit(sundials->ida, residual, t, y_view, yp_view), "IDAInit");
    check(IDASetUserData(sundials->ida, this), "IDASetUserData");
    check(IDASStolerances(sundials->ida, prm.relative_tolerance, prm.absolute_tolerance),
          "IDASStolerances");
    auto id_view = SUNDIALS::internal::make_nvector_view(id, sundials->context);
    check(IDASetId(sundials->ida, id_view), "IDASetId");
    // As advance_to: the error test sees the viscous strains only (the displacements follow
    // from them through equilibrium).
    check(IDASetSuppressAlg(sundials->ida, SUNTRUE), "IDASetSuppressAlg");
    check(IDASetInitStep(sundials->ida, h0), "IDASetInitStep");
    check(IDASetMinStep(sundials->ida, prm.minimum_step), "IDASetMinStep");
    check(IDASetMaxOrd(sundials->ida, static_cast<int>(prm.maximum_order)), "IDASetMaxOrd");
    check(IDASetMaxNonlinIters(sundials->ida, static_cast<int>(prm.max_nonlinear_iterations)),
          "IDASetMaxNonlinIters");
    check(IDASetMaxNumSteps(sundials->ida, 100000), "IDASetMaxNumSteps");

    // The Newton matrix lives in the solid (reduced to the displacements), so IDA gets an empty
    // matrix: the Jacobian function assembles and preconditions, the solver's solve() applies.
    sundials->matrix               = SUNMatNewEmpty(sundials->context);
    sundials->matrix->ops->getid   = [](SUNMatrix) { return SUNMATRIX_CUSTOM; };
    sundials->matrix->ops->zero    = [](SUNMatrix) { return 0; };
    sundials->solver               = SUNLinSolNewEmpty(sundials->context);
    sundials->solver->content      = this;
    sundials->solver->ops->gettype = [](SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; };
    sundials->solver->ops->solve =
        [](SUNLinearSolver ls, SUNMatrix, N_Vector x, N_Vector b, realtype) -> int {
      auto &self = *static_cast<WindowIntegrator *>(ls->content);
      return self.callbacks.solve_with_jacobian(unwrap(b), unwrap_mutable(x));
    };
    check(IDASetLinearSolver(sundials->ida, sundials->solver, sundials->matrix),
          "IDASetLinearSolver");
    auto jacobian = [](realtype tt,
                       realtype cj,
                       N_Vector yy,
                       N_Vector,
                       N_Vector,
                       SUNMatrix,
                       void *data,
                       N_Vector,
                       N_Vector,
                       N_Vector) -> int {
      auto &self = *static_cast<WindowIntegrator *>(data);
      return self.callbacks.setup_jacobian(tt, unwrap(yy), cj);
    };
    check(IDASetJacFn(sundials->ida, jacobian), "IDASetJacFn");
  }

  unsigned long
  WindowIntegrator::advance(const double t_out, VectorType &y, VectorType &yp)
  {
    long steps_before = 0, steps_after = 0;
    check(IDAGetNumSteps(sundials->ida, &steps_before), "IDAGetNumSteps");
    // A stop time, not an output time: IDA must not integrate past the window, whose end the
    // coupling may follow with a load change.
    check(IDASetStopTime(sundials->ida, t_out), "IDASetStopTime");
    auto     y_view  = SUNDIALS::internal::make_nvector_view(y, sundials->context);
    auto     yp_view = SUNDIALS::internal::make_nvector_view(yp, sundials->context);
    realtype t_ret   = t_current;
    while (t_ret < t_out)
      {
        const int status = IDASolve(sundials->ida, t_out, &t_ret, y_view, yp_view, IDA_NORMAL);
        check(status, "IDASolve");
        if (status == IDA_TSTOP_RETURN)
          break;
      }
    t_current = t_out;
    check(IDAGetNumSteps(sundials->ida, &steps_after), "IDAGetNumSteps");
    return static_cast<unsigned long>(steps_after - steps_before);
  }

  // ====================================================================== the solid's side
  // Equilibrium for the current viscous strains (elastic response to a load change): Newton
  // with the instantaneous modulus; one step without contact.
  void
  ViscoelasticSolid::Impl::equilibrate(const double t)
  {
    ++stats.equilibrations;
    BlockVector res(partitioning, comm), dx(partitioning, comm);
    // Reference size of the residual: the larger of the first residual (the out-of-balance
    // load) and the internal force int B^T sigma of the current state (which balances the
    // loads already carried). Relative to the first residual alone, a state that is already in
    // equilibrium (an output time with unchanged loads) would have to reduce its round-off.
    residual(t, y, ydot, res, true);
    double scale = res.block(0).l2_norm();
    for (unsigned int it = 0; it < 50; ++it)
      {
        residual(t, y, ydot, res, false);
        const double norm = res.block(0).l2_norm();
        if (it == 0)
          scale = std::max(scale, norm);
        // The linear solves are inexact (relative tolerance), so the Newton residual cannot
        // drop much below that tolerance times the reference.
        const double tol = std::max(1e-10, 10.0 * prm.linear_solver.tolerance) * scale;
        // Penalty contact is only semi-smooth: a quadrature point at the edge of the contact
        // zone may switch in and out; after 20 iterations a residual reduced by 1e-6 is taken.
        const bool linear = !has_contact() && !prm.discretization.finite_strain;
        if (norm == 0 || norm <= tol || (it > 0 && linear) || (it >= 20 && norm <= 1e-6 * scale))
          break;
        setup_jacobian(t, y, std::numeric_limits<double>::infinity());
        res.block(1) = 0;
        solve_jacobian(res, dx);
        y.block(0) -= dx.block(0);
        // With contact the active set may cycle between iterates (piecewise-linear penalty):
        // halve the step while the residual grows.
        if (!linear)
          for (double step = 0.5; step > 1.0 / 64; step *= 0.5)
            {
              residual(t, y, ydot, res, false);
              if (res.block(0).l2_norm() <= norm)
                break;
              y.block(0).add(step, dx.block(0));
            }
        if (it == 49)
          throw SolveFailure(
              "continuum: equilibrium Newton did not converge in 50 iterations (contact or finite "
              "strain)");
      }
    update_rates();
  }

  void
  ViscoelasticSolid::Impl::update_rates()
  {
    if (n_branches == 0)
      return;
    ghost_a = y.block(0);
    FEValues<dim>               fv(mapping, fe, quadrature, update_gradients);
    std::vector<Tensor<2, dim>> grad(quadrature.size());
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fv.reinit(cell);
          fv[disp].get_function_gradients(ghost_a, grad);
          const auto hist = history.get_data(cell);
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              const SymTensor dev = deviator(law.strain(grad[q]));
              for (unsigned int k = 0; k < n_branches; ++k)
                for (unsigned int c = 0; c < 6; ++c)
                  {
                    const auto i     = hist[q]->first + 6 * k + c;
                    ydot.block(1)[i] = (dev.access_raw_entry(c) - y.block(1)[i]) /
                                       prm.material.branches[k].relaxation_time;
                  }
            }
        }
    ydot.compress(VectorOperation::insert);
  }

  void
  ViscoelasticSolid::Impl::advance_to(const double                       t_end,
                                      const double                       interval,
                                      const std::function<void(double)> &observer)
  {
    if (!(t_end > t_now))
      throw std::invalid_argument("continuum: advance_to(" + std::to_string(t_end) +
                                  ") does not lie after the current time " + std::to_string(t_now));
    // The window integrator's history ends here: its next window starts afresh.
    loads_changed          = true;
    const auto  &ti        = prm.time_integration;
    const double span      = t_end - t_now;
    unsigned int n_outputs = 1;
    if (observer && interval > 0)
      n_outputs = std::max(1u, static_cast<unsigned int>(std::llround(span / interval)));
    // The load may have jumped since the last call: restore equilibrium with the viscous
    // strains held (the instantaneous response), then integrate.
    equilibrate(t_now);
    if (n_branches == 0)
      {
        // Elastic: a sequence of static solves, the velocity by differences.
        const double t0 = t_now;
        for (unsigned int k = 1; k <= n_outputs; ++k)
          {
            const double t = t0 + span * k / n_outputs;
            MPIVector    old(y.block(0));
            t_now = t;
            equilibrate(t);
            ydot.block(0) = y.block(0);
            ydot.block(0) -= old;
            ydot.block(0) *= n_outputs / span;
            keep_good_state();
            if (observer)
              observer(t);
          }
        return;
      }
    // IDA limits the steps per output interval (mxstep = 500, not settable through deal.II's
    // wrapper): report at least 100 times per call and hand every `stride`-th to the observer.
    const unsigned int stride   = std::max(1u, (100 + n_outputs - 1) / n_outputs);
    const double       sub_step = span / (n_outputs * stride);
    using IDA_t                 = SUNDIALS::IDA<BlockVector>;
    IDA_t::AdditionalData data(t_now,
                               t_end,
                               std::min(ti.initial_step, sub_step),
                               sub_step,
                               ti.minimum_step,
                               ti.maximum_order,
                               ti.max_nonlinear_iterations,
                               0.0,
                               ti.absolute_tolerance,
                               ti.relative_tolerance,
                               true,
                               IDA_t::AdditionalData::none,
                               IDA_t::AdditionalData::none);
    IDA_t                 ida(data, comm);
    ++stats.integrator_setups;
    ida.reinit_vector = [this](BlockVector &v) { v.reinit(partitioning, comm); };
    ida.residual      = [this](const double t, const auto &yy, const auto &yp, auto &res) {
      return guarded([&] { residual(t, yy, yp, res, false); });
    };
    ida.setup_jacobian = [this](const double t, const auto &yy, const auto &, const double a) {
      return guarded([&] { setup_jacobian(t, yy, a); });
    };
    ida.solve_with_jacobian = [this](const auto &rhs, auto &dst, const double) {
      return guarded([&] { solve_jacobian(rhs, dst); });
    };
    ida.differential_components = [this]() {
      IndexSet diff(owned.size() + n_q_total);
      for (const auto i : q_owned)
        diff.add_index(owned.size() + i);
      diff.compress();
      return diff;
    };
    const double t_start = t_now;
    ida.output_step =
        [&](const double t, const auto &sol, const auto &sol_dot, const unsigned int) {
          // The first call reports the initial state, already seen by the caller.
          if (t <= t_start + 1e-12 * span)
            return;
          const long index = std::lround((t - t_start) / sub_step);
          if (!observer || index % stride != 0)
            return;
          y     = sol;
          ydot  = sol_dot;
          t_now = t;
          keep_good_state();
          observer(t);
        };
    BlockVector y_work(y), yp_work(ydot);
    callback_error = nullptr;
    try
      {
        stats.time_steps += ida.solve_dae(y_work, yp_work);
      }
    catch (...)
      {
        if (callback_error)
          std::rethrow_exception(callback_error);
        throw;
      }
    y     = y_work;
    ydot  = yp_work;
    t_now = t_end;
  }

  void
  ViscoelasticSolid::Impl::advance_window(const double dt)
  {
    if (!(dt > 0))
      throw std::invalid_argument("continuum: advance_window(" + std::to_string(dt) +
                                  ") needs a positive window");
    const double t_end = t_now + dt;
    struct Lag
    {
      bool &flag;
      ~Lag()
      {
        flag = false;
      }
    } lag{lag_preconditioner};
    lag_preconditioner = true;
    if (n_branches == 0)
      {
        // Elastic: nothing to integrate; equilibrium at the window end, velocity by difference.
        keep_good_state();
        MPIVector old(y.block(0));
        t_now = t_end;
        equilibrate(t_end);
        ydot.block(0) = y.block(0);
        ydot.block(0) -= old;
        ydot.block(0) *= 1.0 / dt;
        loads_changed = false;
        return;
      }
    const auto &ti = prm.time_integration;
    if (ti.window_scheme == "backward-euler")
      {
        backward_euler_window(dt);
        return;
      }
    if (!window)
      {
        BlockVector differential(partitioning, comm);
        differential.block(1) = 1.0;
        WindowIntegrator::Callbacks cb;
        cb.residual = [this](const double t, const auto &yy, const auto &yp, auto &res) {
          return guarded([&] { residual(t, yy, yp, res, false); });
        };
        cb.setup_jacobian = [this](const double t, const auto &yy, const double a) {
          return guarded([&] { setup_jacobian(t, yy, a); });
        };
        cb.solve_with_jacobian = [this](const auto &rhs, auto &dst) {
          return guarded([&] { solve_jacobian(rhs, dst); });
        };
        window = std::make_unique<WindowIntegrator>(ti, comm, differential, std::move(cb));
        ++stats.integrator_setups;
        loads_changed = true;
      }
    keep_good_state(); // the integrator advances y in place
    if (loads_changed || window->time() != t_now || !window->active())
      {
        // A load jump: the algebraic part (equilibrium) is restored with the viscous strains
        // held, and the BDF history, which straddles the jump, is dropped.
        equilibrate(t_now);
        window->restart(t_now, y, ydot, std::min(ti.initial_step, dt));
        ++stats.integrator_reinits;
        loads_changed = false;
      }
    callback_error = nullptr;
    try
      {
        stats.time_steps += window->advance(t_end, y, ydot);
      }
    catch (...)
      {
        window.reset();
        loads_changed = true;
        if (callback_error)
          std::rethrow_exception(callback_error);
        throw;
      }
    t_now = t_end;
  }

  // y_{n+1} solves F(t_{n+1}, y, (y - y_n) / dt) = 0: Newton with J = dF/dy + dF/dy' / dt, the
  // matrix IDA builds for a first-order step of length dt. The new loads of the window enter
  // at its end (the implicit step is the elastic jump and the relaxation at once, so no separate
  // equilibration). With small strain and no contact F is linear in y: one Newton step is the
  // solution, and the matrix (same 1/dt, same stiffness) keeps its factorisation from window to
  // window, so a window costs a residual, the elimination of q and one back-substitution.
  void
  ViscoelasticSolid::Impl::backward_euler_window(const double dt)
  {
    if (linear_window_applies())
      {
        current_state_stays_good();
        linear_window(dt);
        return;
      }
    keep_good_state(); // Newton updates y in place
    const double      t_end = t_now + dt;
    const double      a     = 1.0 / dt;
    const BlockVector y_old(y);
    BlockVector       yp(partitioning, comm), res(partitioning, comm), dx(partitioning, comm);
    const bool        linear        = !has_contact() && !prm.discretization.finite_strain;
    auto              residual_norm = [&] {
      yp = y;
      yp -= y_old;
      yp *= a;
      residual(t_end, y, yp, res, false);
      return res.block(0).l2_norm();
    };
    // Reference size as in equilibrate: the internal force of the state the window starts from
    // or the first residual, whichever is larger; and as there, penalty contact is only
    // semi-smooth, so the step is halved while the residual grows and, after 20 iterations, a
    // residual reduced by 1e-6 is taken.
    double scale = 0;
    if (!linear)
      {
        residual(t_end, y, ydot, res, true);
        scale = res.block(0).l2_norm();
      }
    const unsigned int max_it = 50;
    double             norm   = residual_norm();
    scale                     = std::max(scale, norm);
    const double tol          = std::max(1e-10, 10.0 * prm.linear_solver.tolerance) * scale;
    for (unsigned int it = 0;; ++it)
      {
        if (norm == 0 || (it > 0 && (norm <= tol || (it >= 20 && norm <= 1e-6 * scale))))
          break;
        if (it == max_it)
          throw SolveFailure(
              "continuum: the backward-Euler window at t = " + std::to_string(t_end) +
              " did not converge in " + std::to_string(max_it) +
              " Newton iterations (contact or finite strain); shorten "
              "the window");
        setup_jacobian(t_end, y, a);
        solve_jacobian(res, dx);
        y -= dx;
        if (linear)
          break;
        double trial = residual_norm();
        for (double step = 0.5; trial > norm && step > 1.0 / 64; step *= 0.5)
          {
            y.add(step, dx);
            trial = residual_norm();
          }
        norm = trial;
      }
    ydot = y;
    ydot -= y_old;
    ydot *= a;
    t_now = t_end;
    ++stats.time_steps;
  }
} // namespace cellmech::continuum
