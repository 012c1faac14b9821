#pragma once
// ACP-filament torsion (paper eq 8): the twist between two filaments cross-linked by an ACP,
// a four-body term on (n1, b1, b2, n2) where b1 and b2 are the beads the ACP holds and n1, n2 a
// filament neighbour of each:
//   U = k_t [1 - cos(phi - phi0)] w(s1) w(s2),
// phi the dihedral angle (IUPAC sign: atan2(|b| a . (b x c), (a x b) . (b x c)) with a = x_b1 -
// x_n1, b = x_b2 - x_b1, c = x_n2 - x_b2), phi0 the angle when the constraint was created (the
// relaxed network's own twist, see docs/cytoskeleton.md).
// The dihedral is undefined when an arm is collinear with the axis (sin of the bond angle s -> 0),
// and the exact gradient of eq 8 grows like 1/sin there. w(s), with s = sin^2 of the bond angle at
// b1 (resp. b2), tapers the term smoothly to zero inside a small cone: w = 1 for s >= s_c and
// w = (s/s_c)(2 - s/s_c) below (C1 at s_c), so U, F = -grad U exact, and |F| -> 0 at the
// degeneracy. With s_c = sin^2(10 deg) = 0.030 eq 8 is unchanged outside a 10 degree cone.
// The dihedral is undefined too when the axis vanishes (b1 and b2, on different filaments, meet:
// nothing but the soft DPD repulsion keeps them apart), and the gradient on b1, b2 grows like
// 1/|b| there: a second factor w_b(|b|^2 / b_c^2), of the same form, tapers the term inside the
// axis cutoff b_c (default 0.1, half the ACP rest length). Without it the Table 1 network blew up
// (a torsion force of 5.4e5 on one bead, docs/cytoskeleton.md).

#include "particles/core/topology.h"
#include "particles/forces/force_term.h"

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace cellmech::particles::cytoskeleton
{
  class DihedralTorsion : public ForceTerm
  {
  public:
    static constexpr double default_taper       = 0.030153689607045803; // sin^2(10 deg)
    static constexpr double default_axis_cutoff = 0.1;                  // [length] b_c

    DihedralTorsion(std::string term_name,
                    double      k,
                    double      taper       = default_taper,
                    double      axis_cutoff = default_axis_cutoff);

    std::string
    name() const override
    {
      return term_name;
    }
    const char *
    timer_section() const override
    {
      return "bonded";
    }

    void
    add_dihedral(const std::array<std::uint32_t, 4> &ids, double phi0);

    std::size_t
    remove_dihedrals_if(const std::function<bool(std::size_t)> &remove);

    const Topology<4> &
    dihedrals() const
    {
      return topology;
    }
    double
    rest_angle(std::size_t k) const
    {
      return phi0[k];
    }

    void
    compute(const ForceContext &context, ForceBuffer &forces) override;
    void
    on_reorder(const ParticleSystem &system) override;
    void
    write_state(io::Hdf5File &file, const std::string &group) const override;
    void
    read_state(const io::Hdf5File &file, const std::string &group) override;

    /// The dihedral angle of the bond vectors a, b, c (see above); 0 where undefined.
    static double
    dihedral_angle(const double a[3], const double b[3], const double c[3]);

    /// The dihedral angle of the particles `ids` (by id) in their current positions, with
    /// minimum-image bond vectors: the rest angle of a torsion added to a built network.
    static double
    current_angle(const ParticleSystem               &system,
                  const Box                          &box,
                  double                              time,
                  const std::array<std::uint32_t, 4> &ids);

    /// Energy and forces f[m][d] on the four members for bond vectors a = x1 - x0, b = x2 - x1,
    /// c = x3 - x2; `axis_cutoff` is b_c (see above).
    static double
    torsion_forces(double       k,
                   double       phi0,
                   double       taper,
                   const double a[3],
                   const double b[3],
                   const double c[3],
                   double       f[4][3],
                   double       axis_cutoff = default_axis_cutoff);

  private:
    std::string         term_name;
    double              k;
    double              taper;
    double              axis_cutoff;
    Topology<4>         topology;
    std::vector<double> phi0;
  };
} // namespace cellmech::particles::cytoskeleton
