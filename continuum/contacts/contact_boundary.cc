#include "continuum/contacts/contact_boundary.h"

#include <algorithm>

namespace cellmech::continuum
{
  void
  ContactTally::add(const ContactPoint &c, const double penalty, const double JxW)
  {
    const double tr = penalty * c.depth;
    force += tr * c.normal * JxW;
    (c.on_wall ? wall_force : lip_force) += tr * JxW;
    max_depth    = std::max(max_depth, c.depth);
    max_traction = std::max(max_traction, tr);
  }

  ContactBoundary::ContactBoundary(std::string name, std::vector<unsigned int> boundary_ids)
      : name_(std::move(name))
      , boundary_ids_(std::move(boundary_ids))
  {
  }

  bool
  ContactBoundary::on_boundary(const unsigned int boundary_id) const
  {
    return std::find(boundary_ids_.begin(), boundary_ids_.end(), boundary_id) !=
           boundary_ids_.end();
  }

  bool
  ContactBoundary::add_surface_traction(const dealii::Point<3> &,
                                        const dealii::Tensor<1, 3> &,
                                        double,
                                        dealii::Tensor<1, 3> &) const
  {
    return false;
  }
} // namespace cellmech::continuum
