#pragma once
// Harmonic springs that tie chosen particles to fixed points, U = k/2 |x - a|^2 (LAMMPS's fix
// spring/self): the adhesion of a cell's footprint to the dish, so that the dish, not the cell's
// inertia, carries an indentation's load. The springs act from outside (the anchors are not
// particles), so the term does not conserve momentum; the force they take from their anchors is
// the dish's reaction, reported for the last computed step (a case averages it as it samples).
// The anchors are term state: a checkpoint holds them.

#include "particles/forces/force_term.h"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace cellmech::particles
{
  class AnchorSprings : public ForceTerm
  {
  public:
    /// No anchors until set_anchors(). `stiffness` [energy/length^2] > 0.
    AnchorSprings(std::string term_name, double stiffness);

    std::string
    name() const override
    {
      return term_name;
    }

    bool
    conserves_momentum() const override
    {
      return false;
    }

    /// Particle ids[k] is tied to anchors[k] (unwrapped coordinates). Throws
    /// std::invalid_argument on sizes that do not match or an id given twice.
    void
    set_anchors(std::vector<std::uint32_t> ids, std::vector<Eigen::Vector3d> anchors);

    const std::vector<std::uint32_t> &
    ids() const
    {
      return particle_ids;
    }
    /// The force on the anchors (k sum (x - a)) at the last computed step.
    Eigen::Vector3d
    reaction() const
    {
      return last_reaction;
    }
    void
    compute(const ForceContext &context, ForceBuffer &forces) override;

    void
    write_state(io::Hdf5File &file, const std::string &group) const override;
    void
    read_state(const io::Hdf5File &file, const std::string &group) override;

  private:
    std::string                  term_name;
    double                       spring_constant;
    std::vector<std::uint32_t>   particle_ids;
    std::vector<Eigen::Vector3d> anchor_points;
    Eigen::Vector3d              last_reaction = Eigen::Vector3d::Zero();
  };
} // namespace cellmech::particles
