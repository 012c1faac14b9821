#include "continuum/contacts/placed_contact.h"

#include "continuum/parameters.h"

#include <cmath>

namespace cellmech::continuum
{
  using namespace dealii;

  PlacedContact::PlacedContact(std::shared_ptr<const ContactBoundary> local_contact,
                               std::vector<unsigned int>              boundary_ids,
                               const Vec3                            &origin_point,
                               const Vec3                            &axis)
      : ContactBoundary(local_contact->name(), std::move(boundary_ids))
      , local(std::move(local_contact))
      , origin(origin_point[0], origin_point[1], origin_point[2])
  {
    Tensor<1, 3> e3({axis[0], axis[1], axis[2]});
    if (!(e3.norm() > 0))
      throw ContinuumInputError("Contact axis", "must be a nonzero vector");
    e3 /= e3.norm();
    // Any unit vector normal to the axis will do (the obstacles are axisymmetric or say their
    // own orientation about +z); the body axis least aligned with e3 keeps it well conditioned.
    Tensor<1, 3> t;
    t[std::abs(e3[0]) <= std::abs(e3[1]) && std::abs(e3[0]) <= std::abs(e3[2])
          ? 0
          : (std::abs(e3[1]) <= std::abs(e3[2]) ? 1 : 2)] = 1;
    Tensor<1, 3> e1                                       = t - (t * e3) * e3;
    e1 /= e1.norm();
    const Tensor<1, 3> e2 = cross_product_3d(e3, e1);
    for (unsigned int j = 0; j < 3; ++j)
      {
        Q[0][j] = e1[j];
        Q[1][j] = e2[j];
        Q[2][j] = e3[j];
      }
  }

  Point<3>
  PlacedContact::to_local(const Point<3> &x) const
  {
    return Point<3>(Q * (x - origin));
  }

  Tensor<1, 3>
  PlacedContact::to_local(const Tensor<1, 3> &v) const
  {
    return Q * v;
  }

  Tensor<1, 3>
  PlacedContact::to_body(const Tensor<1, 3> &v) const
  {
    return transpose(Q) * v;
  }

  ContactPoint
  PlacedContact::gap(const Point<3> &X, const Tensor<1, 3> &u, const double t) const
  {
    ContactPoint c      = local->gap(to_local(X), to_local(u), t);
    c.normal            = to_body(c.normal);
    c.normal_derivative = transpose(Q) * c.normal_derivative * Q;
    return c;
  }

  bool
  PlacedContact::add_surface_traction(const Point<3>     &X,
                                      const Tensor<1, 3> &N,
                                      const double        t,
                                      Tensor<1, 3>       &traction) const
  {
    Tensor<1, 3> local_traction;
    if (!local->add_surface_traction(to_local(X), to_local(N), t, local_traction))
      return false;
    traction += to_body(local_traction);
    return true;
  }
} // namespace cellmech::continuum
