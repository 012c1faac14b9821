#pragma once
// A body-force field on chosen species inside a region: uniform, or of constant magnitude pointing
// to a point or to an axis (the suction field of a holding pipette points into its mouth). Inside
// the region the field derives from a potential: U = -F.r (uniform), U = m |r - p| (to a point), U
// = m dist(r, axis) (to an axis); a negative magnitude points away.

#include "particles/core/region.h"
#include "particles/forces/force_term.h"

#include <Eigen/Core>

#include <vector>

namespace cellmech::particles
{
  class ExternalField : public ForceTerm
  {
  public:
    enum class Shape
    {
      uniform,
      to_point,
      to_axis
    };

    /// vector: the force (uniform), the point (to_point) or a point on the axis (to_axis);
    /// axis_direction: used by to_axis; magnitude: used by to_point and to_axis.
    ExternalField(std::vector<bool>      acts_on_species,
                  Region                 region,
                  Shape                  shape,
                  const Eigen::Vector3d &vector,
                  const Eigen::Vector3d &axis_direction,
                  double                 magnitude);

    bool
    conserves_momentum() const override
    {
      return false; // a field acts from outside
    }

    std::string
    name() const override
    {
      return "external field";
    }

    void
    compute(const ForceContext &context, ForceBuffer &forces) override;

    /// Force and potential energy on one particle at r (zero outside the region).
    double
    force_at(const Eigen::Vector3d &r, Eigen::Vector3d &f) const;

  private:
    std::vector<bool> species_mask;
    Region            where;
    Shape             shape;
    Eigen::Vector3d   vec;
    Eigen::Vector3d   axis;
    double            magnitude;
  };
} // namespace cellmech::particles
