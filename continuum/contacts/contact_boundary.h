#pragma once
// A rigid obstacle or surface load acting on boundary faces by frictionless penalty contact. The
// solver only sees this interface: at each face quadrature point it asks for the penetration and
// the obstacle's normal, adds the penalty traction eps * depth * normal and its stiffness, and
// tallies the force. The cone indenter and the pipette are two implementations; the coupling may
// add its own.
#include "continuum/parameters.h"

#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <functional>
#include <string>
#include <vector>

namespace cellmech::continuum
{
  /// Penetration at one surface point: depth > 0 inside the obstacle, the unit normal pushing
  /// the body out of it; `on_wall` tells the pipette's inner wall from its lip.
  struct ContactPoint
  {
    double               depth = 0;
    dealii::Tensor<1, 3> normal;
    bool                 on_wall = false;
    /// d normal / d x of a curved obstacle (zero for a flat one). The penalty traction
    /// eps * depth * n turns with the normal as the point slides over a rounded lip, so the
    /// consistent stiffness is eps (n n - depth dn/dx): without the second term Newton converges
    /// only linearly once the penetration is a fair part of the lip's radius.
    dealii::Tensor<2, 3> normal_derivative;
  };

  /// Force of one contact on the body, integrated over the contact quadrature points.
  struct ContactTally
  {
    dealii::Tensor<1, 3> force;
    double               wall_force   = 0; ///< magnitude from points with on_wall
    double               lip_force    = 0; ///< magnitude from the other points
    double               max_depth    = 0;
    double               max_traction = 0;

    void
    add(const ContactPoint &c, double penalty, double JxW);
  };

  class ContactBoundary
  {
  public:
    ContactBoundary(std::string name, std::vector<unsigned int> boundary_ids);
    virtual ~ContactBoundary() = default;

    const std::string &
    name() const
    {
      return name_;
    }
    /// Whether the contact acts on faces with this boundary id at all (enabled or not).
    bool
    on_boundary(unsigned int boundary_id) const;
    /// Whether it acts at the reference point X now: enabled and inside its region.
    bool
    active_at(const dealii::Point<3> &X) const
    {
      return enabled && (!region || region({X[0], X[1], X[2]}));
    }

    /// Penetration of the surface point with reference position X and displacement u at time t.
    virtual ContactPoint
    gap(const dealii::Point<3> &X, const dealii::Tensor<1, 3> &u, double t) const = 0;
    /// Penalty stiffness eps [pressure / length]: traction eps * depth along the normal.
    virtual double
    penalty() const = 0;
    /// Adds a prescribed surface traction that comes with the obstacle (the pipette's suction)
    /// at X with outward reference normal N; returns whether it added one.
    virtual bool
    add_surface_traction(const dealii::Point<3>     &X,
                         const dealii::Tensor<1, 3> &N,
                         double                      t,
                         dealii::Tensor<1, 3>       &traction) const;

    /// A disabled contact exerts nothing (neither penalty nor surface traction).
    bool enabled = true;
    /// Where it may act (reference position of the surface point); empty: everywhere on its
    /// boundaries. Lets the coupling hand a region of the surface to the particles.
    std::function<bool(const Vec3 &)> region;

  private:
    std::string               name_;
    std::vector<unsigned int> boundary_ids_;
  };
} // namespace cellmech::continuum
