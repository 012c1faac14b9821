#pragma once
#include "continuum/contacts/contact_boundary.h"
#include "continuum/contacts/obstacles.h"

namespace cellmech::continuum
{
  /// The cone of ConeIndenter as a contact boundary (name "indenter").
  class ConeIndenterBoundary : public ContactBoundary
  {
  public:
    /// Throws ContinuumInputError for a half angle outside (0, 90) degrees or a penalty <= 0.
    explicit ConeIndenterBoundary(const ConeIndenter &cone);
    ContactPoint
    gap(const dealii::Point<3> &X, const dealii::Tensor<1, 3> &u, double t) const override;
    double
    penalty() const override
    {
      return cone.penalty;
    }

    /// The probe's height above its lowest point at distance r from its axis.
    double
    profile_height(double r) const;

  private:
    ConeIndenter cone;
  };
} // namespace cellmech::continuum
