#pragma once
// Descriptions of the rigid obstacles the cases use (cone indenter, holding pipette). Free of
// deal.II headers: cases fill them in and hand them to ViscoelasticSolid::set_indenter /
// set_pipette, which wrap them in ContactBoundary implementations (cone_indenter.h, pipette.h).
#include <array>
#include <functional>
#include <limits>
#include <vector>

namespace cellmech::continuum
{
  /// Rigid cone pressed along -z with its lowest point at `apex(t)`; frictionless penalty
  /// contact with the boundary faces listed in `boundary_ids`. With `tip_radius` R_t > 0 the
  /// tip is a spherical cap tangent to the flanks (an AFM tip, and the particle probe of
  /// particles/builders/cone_probe.h): the profile height above the lowest point is
  /// R_t - sqrt(R_t^2 - r^2) out to r = R_t cos(alpha), then the flank, C^1 across the circle.
  ///
  /// `linearized` (default): the small-strain (Signorini) contact of Sneddon's theory, a vertical
  /// gap between the surface height z + u_z and the cone flank at the point's reference radius,
  /// force along -z. Otherwise the gap is the normal distance of the displaced point x + u to the
  /// flank: radial displacements move surface points under deeper parts of the cone, a
  /// finite-deformation effect outside Sneddon's theory (Hay et al. 1999) that made the 70-degree
  /// indentation of docs/continuum.md 4 % stiffer.
  struct ConeIndenter
  {
    std::function<std::array<double, 3>(double t)> apex;
    double                                         half_angle = 0.0; ///< rad
    double                                         penalty    = 0.0; ///< [pressure / length]
    std::vector<unsigned int>                      boundary_ids;
    bool                                           linearized = true;
    double                                         tip_radius = 0.0; ///< [length] 0: sharp
  };

  /// Holding pipette along +z (axis through `axis_point`), mouth at z = mouth_z, inner radius
  /// R_p, wall thickness w. Suction pressure acts on the surface inside the mouth (decided in the
  /// reference configuration). Frictionless penalty contact with the pipette depends on `lip`:
  ///  - `flat`: the rim only, the plane z = mouth_z on the annulus R_p < r < R_p + w, along -z
  ///    (no inner-wall contact).
  ///  - `rounded`: the wall's cross-section in the (r, z) half-plane is a capsule, the segment
  ///    from (R_p + w/2, mouth_z + w/2) to (R_p + w/2, mouth_z + wall_length) with radius w/2 (a
  ///    fire-polished lip); its lowest point touches z = mouth_z and its inner side is r = R_p.
  ///    One smooth normal covers the rim and the inner wall (rounded_lip_gap).
  /// With `linearized` (default, small strain) the radial position is the reference radius (flat)
  /// or the reference radius plus the radial displacement along the reference radial direction
  /// (rounded); otherwise the displaced point's radius and radial direction.
  struct Pipette
  {
    enum class Lip
    {
      flat,
      rounded
    };
    std::array<double, 3>           axis_point{0, 0, 0};
    double                          mouth_z        = 0.0;
    double                          inner_radius   = 0.0;
    double                          wall_thickness = 0.0;
    std::function<double(double t)> suction_pressure; ///< Delta P(t) >= 0 pulls into the pipette
    double                          penalty = 0.0;
    std::vector<unsigned int>       boundary_ids;
    bool                            linearized = true;
    Lip                             lip        = Lip::flat;
    /// Height of the capsule segment's top above the mouth (rounded lip), >= w/2.
    double wall_length = std::numeric_limits<double>::infinity();
  };

  /// Rounded lip in the (r, z) half-plane: gap g = |p - q| - w/2 of the point p = (r, z) with q
  /// the closest point of the capsule segment, and the unit normal (p - q)/|p - q| (components
  /// along the radial direction and z) that pushes the body out of the wall; g < 0 is
  /// penetration. `on_wall`: q lies above the lip's lowest circle centre (inner wall contact).
  struct LipGap
  {
    double gap      = 0;
    double normal_r = 0;
    double normal_z = 0;
    bool   on_wall  = false;
    /// Curvature of the distance in the (r, z) plane: 1 / distance where the nearest point is
    /// an end of the lip's core segment (the rounded lip), 0 along the straight inner wall.
    double in_plane_curvature = 0;
  };
  LipGap
  rounded_lip_gap(const Pipette &pipette, double r, double z);
} // namespace cellmech::continuum
