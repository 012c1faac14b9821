#pragma once
// A contact described in a frame of its own, placed on the body by a rigid motion: the obstacles
// of obstacles.h work along fixed axes (the pipette's bore along +z), and a case whose tool lies
// along another axis (microinjection's holding pipette, along -y) places one instead of
// re-deriving its geometry. Points, displacements and normals go into the obstacle's frame; the
// normals and tractions it returns come back into the body's.
#include "continuum/contacts/contact_boundary.h"

#include <memory>

namespace cellmech::continuum
{
  class PlacedContact : public ContactBoundary
  {
  public:
    /// `local` acts in its frame; a body point x is there Q (x - origin), with Q the rotation
    /// that takes the unit vector `axis` to +z. The placed contact has `local`'s name and acts
    /// on `boundary_ids`; its own `enabled` and `region` (body frame) decide where it acts,
    /// `local`'s are not consulted. Throws ContinuumInputError for a zero axis.
    PlacedContact(std::shared_ptr<const ContactBoundary> local,
                  std::vector<unsigned int>              boundary_ids,
                  const Vec3                            &origin,
                  const Vec3                            &axis);

    ContactPoint
    gap(const dealii::Point<3> &X, const dealii::Tensor<1, 3> &u, double t) const override;
    double
    penalty() const override
    {
      return local->penalty();
    }
    bool
    add_surface_traction(const dealii::Point<3>     &X,
                         const dealii::Tensor<1, 3> &N,
                         double                      t,
                         dealii::Tensor<1, 3>       &traction) const override;

    /// The body point x in the contact's frame, and a body-frame vector there.
    dealii::Point<3>
    to_local(const dealii::Point<3> &x) const;
    dealii::Tensor<1, 3>
    to_local(const dealii::Tensor<1, 3> &v) const;
    dealii::Tensor<1, 3>
    to_body(const dealii::Tensor<1, 3> &v) const;

  private:
    std::shared_ptr<const ContactBoundary> local;
    dealii::Point<3>                       origin;
    dealii::Tensor<2, 3>                   Q; ///< rows: the contact's x, y, z axes in the body
  };
} // namespace cellmech::continuum
