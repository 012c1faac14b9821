#pragma once
// The particle patch of a whole cell for coupled runs: DPD particles only in the region
// d(X) = |X - c| < R_patch + w (+ the padding of force blending) around the tool (c: the point of
// the cell surface on the tool axis, R_patch the patch radius, w the handshake shell width); the
// rest of the cell is finite elements. The patch holds a fine spherical cap of the membrane (an
// open mesh cut from a sphere of the patch's edge length: the tip needs a finer membrane than the
// whole-cell particle model) and the cytoskeleton of the region: the network generated for the
// whole cell at the scene's density, as build_whole_cell() does, then only its particles inside the
// region kept (filaments cut where they leave it, bonds, angles and torsions that reach out
// dropped), linked to the cap as build_whole_cell() links the membrane.
//
// Scene block (declare_parameters): `Coupling` (patch radius, handshake width, patch edge length).

#include "particles/builders/relaxed_cell_shape.h"
#include "particles/builders/whole_cell.h"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::particles
{
  struct CellPatchParameters
  {
    /// Unit vector from the cell centre to the patch centre (the tool axis); set by the case,
    /// not a scene entry (normalised by the builder).
    Eigen::Vector3d centre_direction = Eigen::Vector3d::UnitZ();
    double          patch_radius     = 3.0;  ///< [length] R_patch
    double          shell_width      = 1.0;  ///< [length] w, the handshake shell outside R_patch
    double          edge_length      = 0.35; ///< [length] target mean edge of the membrane cap
    /// [length] particles beyond the shell (force blending's padding; 0 under energy blending)
    double padding = 0;
    /// A relaxed particles-only state of the same cell whose shape the patch starts in
    /// (`Coupling/Rest shape`); empty: the sphere as built.
    std::string rest_shape_file;

    /// Declares "Patch edge length" in the top-level subsection Coupling; parse_parameters also
    /// reads that section's "Patch radius", "Handshake width" and, under "Blending = force",
    /// "Padding width", which the coupling declares.
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
    /// Throws ParameterError (Coupling/...) for values impossible on a cell of radius `radius`.
    void
    validate(double radius) const;
  };

  struct CellPatch
  {
    /// The cap (an open mesh), the region's network and its links to the cap; install_patch()
    /// sets the term pointers. mean_edge_length is the cap's.
    WholeCell       cell;
    Eigen::Vector3d centre       = Eigen::Vector3d::Zero(); ///< c
    double          patch_radius = 0, shell_width = 0, padding = 0;

    /// Every particle the builder created (membrane, beads, ACPs, in this order), with the
    /// position it starts from (as built, or in the rest shape) and d(X) = |X - c| there, for
    /// the coupling's weights.
    std::vector<std::uint32_t>   ids;
    std::vector<Eigen::Vector3d> reference_positions;
    std::vector<double>          distance;

    /// With a rest shape (CellPatchParameters::rest_shape_file): the relaxed particle cell.
    /// The particles are created where they were built, so that the terms installed on them
    /// take their rest lengths, angles and areas from the built cell as the particle cell's do;
    /// move_to_rest_shape() then places them at their reference positions. c is then the point
    /// of the relaxed membrane on the tool axis, and the region is cut and its distances d
    /// measured in the relaxed shape.
    std::shared_ptr<const RelaxedCellShape> rest_shape;

    /// What the whole-cell network had before the region was cut out of it.
    std::size_t network_beads = 0, network_acps = 0, network_filaments = 0;

    /// R_patch + w: the outer edge of the handshake shell.
    double
    outer_radius() const
    {
      return patch_radius + shell_width;
    }
    /// R_patch + w + padding: every particle lies closer than this to the centre.
    double
    particle_radius() const
    {
      return outer_radius() + padding;
    }
  };

  /// The sphere vertex count whose mean edge is at most `edge_length` on radius `radius` (the
  /// relaxed sphere's mean edge is ~0.7 % above that of equilateral triangles of the same area).
  unsigned int
  sphere_vertices_for_edge(double radius, double edge_length);

  /// Create the patch's particles: species "membrane", "actin" and "acp" must be in the table.
  /// Throws ParameterError (Coupling/..., or Cytoskeleton/Actin number when the whole-cell
  /// network does not fit), std::runtime_error if the cap is not a disc.
  CellPatch
  build_cell_patch(ParticleSystem            &system,
                   const WholeCellParameters &cell_parameters,
                   const CellPatchParameters &patch_parameters);

  /// The patch's force terms and hooks, as install() creates those of the whole cell, but
  /// without the global area and volume terms: the cap encloses no volume, and its area is not
  /// the cell's (the continuum holds both globally). Call before Engine::setup().
  CellTerms
  install_patch(CellPatch &patch, Engine &engine, const WholeCellParameters &cell_parameters);

  /// With a rest shape: every particle of the patch to its place in it, at rest (after the
  /// terms are installed, before the weights are set). Without one: nothing.
  void
  move_to_rest_shape(const CellPatch &patch, ParticleSystem &system);
} // namespace cellmech::particles
