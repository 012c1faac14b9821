#pragma once
#include "continuum/contacts/contact_boundary.h"
#include "continuum/contacts/obstacles.h"

namespace cellmech::continuum
{
  /// The holding pipette as a contact boundary (name "pipette"): rim or rounded lip by penalty,
  /// suction on the surface inside the mouth.
  class PipetteBoundary : public ContactBoundary
  {
  public:
    /// Throws ContinuumInputError for a non-positive radius, wall thickness or penalty, or a
    /// rounded lip shorter than half the wall.
    explicit PipetteBoundary(const Pipette &pipette);
    ContactPoint
    gap(const dealii::Point<3> &X, const dealii::Tensor<1, 3> &u, double t) const override;
    double
    penalty() const override
    {
      return pip.penalty;
    }
    bool
    add_surface_traction(const dealii::Point<3>     &X,
                         const dealii::Tensor<1, 3> &N,
                         double                      t,
                         dealii::Tensor<1, 3>       &traction) const override;
    const Pipette &
    description() const
    {
      return pip;
    }

  private:
    Pipette pip;
  };
} // namespace cellmech::continuum
