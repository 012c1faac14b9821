#pragma once
// The regions of a coupled cell and the blending weight between them (Badia et al. 2008;
// bridging domain, Xiao & Belytschko 2004): the particle patch P, a ball of radius R_P around the
// patch centre (a point on the cell surface on the tool axis, so that P is the membrane cap and
// the cytoskeleton under it), the handshake shell H of width w around P, and the continuum C
// beyond. The weight alpha(X) of a reference position X is 1 in P, 0 in C and falls across H
// linearly or as a C1 smoothstep of d = |X - centre|. Particle terms are scaled by alpha, the
// finite-element material by 1 - alpha (with a floor), so that every piece of the cell is counted
// once. With a floor alpha_f the weight falls from 1 to alpha_f across H and is 0 beyond.

#include <Eigen/Core>

#include <string>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::coupling
{
  enum class ZoneRegion
  {
    patch,
    handshake,
    continuum
  };

  struct HandshakeZone
  {
    enum class Profile
    {
      linear,
      smooth
    };

    Eigen::Vector3d centre       = Eigen::Vector3d::Zero(); ///< set by the case (tool axis)
    double          patch_radius = 3.0;                     ///< R_P
    double          width        = 2.0;                     ///< w
    Profile         profile      = Profile::linear;
    /// alpha at the outer edge of H: the particles end there with this weight (and the
    /// elements take 1 - floor). 0: alpha falls to 0; then the outermost particles' fine motion
    /// has no stiffness at all and diffuses.
    double floor = 0;

    /// Declares "Patch radius", "Handshake width", "Weight profile" and "Particle weight floor" in
    /// the current subsection (the scene's `Coupling`).
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    /// Throws ParameterError for a non-positive radius or width.
    void
    parse_parameters(const dealii::ParameterHandler &prm);

    double
    distance(const Eigen::Vector3d &X) const
    {
      return (X - centre).norm();
    }
    ZoneRegion
    region(const Eigen::Vector3d &X) const;
    /// The blending weight alpha(X) in [0, 1].
    double
    alpha(const Eigen::Vector3d &X) const;
    /// The outer radius of H: no particle lies beyond it.
    double
    outer_radius() const
    {
      return patch_radius + width;
    }
  };
} // namespace cellmech::coupling
