#pragma once
// The uniform interface of all force terms (LAMMPS "styles"): a term adds its forces to the
// fixed-point ForceBuffer and, on observation steps, tallies its energy and virial. A term that
// finds the state unphysical (an over-stretched bond) throws InstabilityError
// (particles/core/instability_error.h) from compute(), outside any OpenMP region; the engine adds
// the step and time, saves the last good state and stops the run. The virial is kept in three parts
// (conservative, dissipative, random) so that each contribution to the pressure tensor can be read
// separately. A term that the scene does not name is never constructed.

#include "particles/core/box.h"
#include "particles/core/engine_component.h"
#include "particles/core/force_buffer.h"
#include "particles/core/instability_error.h"
#include "particles/core/neighbour_list.h"
#include "particles/core/particle_system.h"
#include "particles/io/hdf5_file.h"

#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace cellmech::particles
{
  /// Symmetric tensor components in the order xx, yy, zz, xy, xz, yz.
  using SymmetricTensor = std::array<double, 6>;

  struct VirialTally
  {
    double          energy = 0;
    SymmetricTensor conservative{};
    SymmetricTensor dissipative{};
    SymmetricTensor random{};

    VirialTally &
    operator+=(const VirialTally &o);
  };

  /// Float copies of the state that kernels read every step, one 16-byte record a particle:
  /// position (x, y, z, species) and Groot-Warren predicted velocity (u, v, w, id), the species
  /// and the global id as the bit patterns of 32-bit integers. Single precision halves the memory
  /// traffic of the pair loop, and a record is one 128-bit load, where separate rows would take a
  /// gather each; the state itself (positions, velocities, forces) stays in double and fixed
  /// point.
  struct KernelState
  {
    static constexpr std::size_t record = 4;

    std::vector<float> positions;  ///< x, y, z, species of particle i at [4 i, 4 i + 4)
    std::vector<float> velocities; ///< u, v, w, id of particle i at [4 i, 4 i + 4)

    void
    resize(std::size_t n);

    const float *
    position(std::size_t i) const
    {
      return positions.data() + record * i;
    }
    const float *
    velocity(std::size_t i) const
    {
      return velocities.data() + record * i;
    }

    void
    set_position(std::size_t i, double x, double y, double z, SpeciesIndex species)
    {
      set_record(positions, i, x, y, z, species);
    }
    void
    set_velocity(std::size_t i, double u, double v, double w, std::uint32_t id)
    {
      set_record(velocities, i, u, v, w, id);
    }
    /// A change of the predicted u (a Lees-Edwards boundary crossed).
    void
    add_to_u(std::size_t i, double du)
    {
      velocities[record * i] += static_cast<float>(du);
    }

    /// The float that holds the integer `bits`.
    static float
    bits_as_float(std::uint32_t bits)
    {
      float f;
      std::memcpy(&f, &bits, sizeof f);
      return f;
    }

  private:
    static void
    set_record(std::vector<float> &rows,
               std::size_t         i,
               double              a,
               double              b,
               double              c,
               std::uint32_t       bits)
    {
      float *r = rows.data() + record * i;
      r[0]     = static_cast<float>(a);
      r[1]     = static_cast<float>(b);
      r[2]     = static_cast<float>(c);
      r[3]     = bits_as_float(bits);
    }
  };

  struct ForceContext
  {
    const ParticleSystem &system;
    const Box            &box;
    const NeighbourList  *neighbour_list; ///< null when no pair term needs one
    const KernelState    &kernel_state;
    double                time;
    double                time_step;
    std::uint64_t         step;
    std::uint32_t         seed;
    /// Observation: when non-null, tally energy and virial; bin_of[i] picks the tally of particle i
    /// (species, region), or bin 0 for all when bin_of is null.
    std::vector<VirialTally>        *tallies = nullptr;
    const std::vector<std::uint8_t> *bin_of  = nullptr;
  };

  class ForceTerm : public EngineComponent
  {
  public:
    const char *
    timer_section() const override
    {
      return "other forces";
    }

    /// Whether the term's forces sum to zero (pair and bonded terms: Newton's third law). A term
    /// that acts from outside the system (a field, a thermostat's friction and noise, forces set
    /// by a coupling) does not, and then the total momentum is not conserved.
    virtual bool
    conserves_momentum() const
    {
      return true;
    }

    /// Species pairs this term needs listed, and their cutoffs (pair terms); default: none.
    virtual void
    request_cutoffs(PairCutoffTable &) const
    {
    }

    virtual void
    compute(const ForceContext &context, ForceBuffer &forces) = 0;
  };
} // namespace cellmech::particles
