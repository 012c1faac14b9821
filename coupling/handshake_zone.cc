#include "coupling/handshake_zone.h"

#include "particles/core/parameter_error.h"

#include <deal.II/base/parameter_handler.h>

#include <algorithm>

namespace cellmech::coupling
{
  void
  HandshakeZone::declare_parameters(dealii::ParameterHandler &prm)
  {
    using dealii::Patterns::Double;
    using dealii::Patterns::Selection;
    prm.declare_entry("Patch radius",
                      "3.0",
                      Double(0),
                      "[length] R_P: radius of the particle patch, a ball around the point where "
                      "the tool axis meets the cell surface.");
    prm.declare_entry("Handshake width",
                      "2.0",
                      Double(0),
                      "[length] w: width of the handshake shell around the patch, in which the "
                      "particle weight alpha falls from 1 to 0; at least twice the pair cutoff "
                      "and twice the finite-element cell size.");
    prm.declare_entry("Weight profile",
                      "linear",
                      Selection("linear|smooth"),
                      "[-] How alpha falls across the shell: linear in the distance, or the C1 "
                      "smoothstep 3 s^2 - 2 s^3.");
    prm.declare_entry("Particle weight floor",
                      "0.3",
                      Double(0, 1),
                      "[-] alpha at the outer edge of the shell, where the particles end. With 0 "
                      "the outermost particles keep no stiffness against motion the elements "
                      "cannot represent, and a membrane's bonds there tear by thermal motion.");
  }

  void
  HandshakeZone::parse_parameters(const dealii::ParameterHandler &prm)
  {
    patch_radius = prm.get_double("Patch radius");
    width        = prm.get_double("Handshake width");
    profile      = prm.get("Weight profile") == "smooth" ? Profile::smooth : Profile::linear;
    floor        = prm.get_double("Particle weight floor");
    if (!(patch_radius > 0))
      throw particles::ParameterError("Coupling/Patch radius", "must be positive");
    if (!(width > 0))
      throw particles::ParameterError("Coupling/Handshake width", "must be positive");
  }

  ZoneRegion
  HandshakeZone::region(const Eigen::Vector3d &X) const
  {
    const double d = distance(X);
    if (d < patch_radius)
      return ZoneRegion::patch;
    return d < outer_radius() ? ZoneRegion::handshake : ZoneRegion::continuum;
  }

  double
  HandshakeZone::alpha(const Eigen::Vector3d &X) const
  {
    const double d = distance(X);
    if (d >= outer_radius())
      return 0.0;
    const double s    = std::clamp((d - patch_radius) / width, 0.0, 1.0);
    const double fall = profile == Profile::linear ? s : s * s * (3 - 2 * s);
    return 1 - (1 - floor) * fall;
  }
} // namespace cellmech::coupling
