#pragma once
// A whole-cell case run coupled (`Model = coupled`, docs/coupling.md): particles only in the
// patch of the cell around the tool (WholeCellRun with a CellPatch), the whole cell a
// finite-element viscoelastic ball (continuum/) whose surface carries the membrane's continuum
// moduli where the membrane is not particles, the handshake shell between them (coupling/).
// CoupledCell sets the blending weights on the patch's terms, builds the ball, the tether and
// the window driver, and hands the run its window runner: the case's phases stay as they are.

#include "cases/common/whole_cell_case.h"
#include "continuum/contacts/contact_boundary.h"
#include "continuum/parameters.h"
#include "continuum/viscoelastic_solid.h"
#include "coupling/coupled_driver.h"
#include "coupling/patch_area.h"
#include "coupling/patch_volume.h"
#include "particles/builders/cell_patch.h"

#include <memory>
#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech
{
  /// `Model`: which description of the cell a whole-cell case runs.
  enum class CellModel
  {
    particles,
    coupled,
    continuum
  };

  /// Declares the top-level `Model` entry.
  void
  declare_cell_model(dealii::ParameterHandler &prm);
  CellModel
  parse_cell_model(const dealii::ParameterHandler &prm);

  /// The scene blocks of a coupled run: `Coupling` (handshake, tether, windows, patch edge) and
  /// `Continuum` (mesh, bulk material, solvers; the geometry is the cell's).
  struct CoupledCellScene
  {
    coupling::CouplingParameters   coupling;
    particles::CellPatchParameters patch;
    continuum::Parameters          continuum;
    double                         flattening = 0.3; ///< contact patch radius / R on the dish
    /// The ball rests on a dish: flattened by `flattening`, its flat face clamped. Without a dish
    /// (set by the case before parse_parameters, as declared) the ball is whole and the case's
    /// own contacts hold it (CoupledCell's `supports`).
    bool dish = true;

    /// Declares `Coupling` and `Continuum` (its bulk Prony series defaulting to the calibrated
    /// bulk of the coupled cases, cases/common/calibrated_bulk_coupled.prm, docs/bulk.md);
    /// `Coupling/Flattening fraction` only with a dish.
    static void
    declare_parameters(dealii::ParameterHandler &prm, bool dish = true);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// The finite-element ball of the cell `cell` (the scene's Continuum section, shaped as the
  /// cell, flattened on the dish if the scene has one, refined within `refinement_radius` of
  /// `refinement_centre`): the continuum half of a coupled run, and the whole cell of
  /// `Model = continuum`. With `rest_shape` the mesh is mapped onto that relaxed particle cell's
  /// membrane along rays from the cell centre (Coupling/Rest shape).
  continuum::Parameters
  continuum_cell_parameters(
      const CoupledCellScene                                   &scene,
      const particles::WholeCellParameters                     &cell,
      const Eigen::Vector3d                                    &refinement_centre,
      double                                                    refinement_radius,
      const std::shared_ptr<const particles::RelaxedCellShape> &rest_shape = nullptr);

  /// The area modulus of the ball's surface membrane, 2 mu0 + k_d, plus k_a where the membrane's
  /// total area is not held across both halves (only locally, then).
  double
  surface_membrane_area_modulus(const particles::WholeCellParameters &cell, bool global_area);

  /// The flat face (boundary 1) of a ball of continuum_cell_parameters clamped: the dish.
  void
  clamp_on_dish(continuum::ViscoelasticSolid &ball);

  /// ball.setup() for a ball of continuum_cell_parameters: a geometry it refuses is an
  /// InputError naming the scene's entry (Coupling/Flattening fraction or Continuum/...).
  void
  set_up_cell_ball(continuum::ViscoelasticSolid &ball);

  class CoupledCell
  {
  public:
    /// After run.start_engine(): the patch's terms get their weights alpha, the ball of the
    /// cell (centre and radius of `cell`, flat bottom clamped on the dish) its material weight
    /// 1 - alpha and the surface membrane, the handshake particles their tether; the run then
    /// advances in coupling windows. `supports` are contacts on the ball's surface (boundary 0)
    /// added before its set-up; a scene without a dish needs at least one (otherwise only the
    /// tether would hold the ball).
    CoupledCell(const CoupledCellScene                                         &scene,
                const particles::WholeCellParameters                           &cell,
                WholeCellRun                                                   &run,
                const std::vector<std::shared_ptr<continuum::ContactBoundary>> &supports = {});

    continuum::ViscoelasticSolid &
    solid()
    {
      return *ball;
    }
    coupling::CoupledDriver &
    driver()
    {
      return *window_driver;
    }
    const coupling::HandshakeZone &
    zone() const
    {
      return handshake;
    }
    const coupling::HandshakeTether &
    tether() const
    {
      return *tether_term;
    }
    double
    particles_per_fe_cell() const
    {
      return particles_per_cell;
    }
    /// The figures of a coupled run for summary.json: particles, FE dofs, handshake particles
    /// per FE cell, the tether's share of the energy, the wall time of each half.
    void
    report(ResultSink &results, double particle_potential_energy);
    /// The ball's state next to the particle checkpoint `particle_state` (a file in
    /// `directory` of the same instant: the continuum first advances over the steps of the
    /// current, incomplete window): <instant>_continuum.xdmf + .h5, and <instant>_coupled.xdmf,
    /// which shows the mesh and the particles together (ParaView: open it, Xdmf3ReaderS).
    void
    output(const std::string &directory,
           const std::string &instant,
           const std::string &particle_state,
           std::size_t        n_particles);

  private:
    /// The cell's volume constraint over the cap and the ball (coupling/patch_volume.h).
    void
    couple_volume(const particles::WholeCellParameters &cell,
                  const particles::CellPatch           &patch,
                  particles::Engine                    &engine);
    /// The membrane's area constraint over the cap and the ball (coupling/patch_area.h).
    void
    couple_area(const particles::WholeCellParameters &cell,
                const particles::CellPatch           &patch,
                particles::Engine                    &engine);

    coupling::HandshakeZone                       handshake;
    particles::Blending                           blend = particles::Blending::energy;
    std::unique_ptr<continuum::ViscoelasticSolid> ball;
    /// The particle cell's relaxed shape the cell starts in (Coupling/Rest shape), or null.
    std::shared_ptr<const particles::RelaxedCellShape> rest_shape;
    coupling::HandshakeTether                         *tether_term = nullptr;
    coupling::WindowLoadAverage                       *average     = nullptr;
    coupling::PatchVolume                             *volume_term = nullptr;
    coupling::PatchArea                               *area_term   = nullptr;
    std::unique_ptr<coupling::CoupledDriver>           window_driver;
    double                                             particles_per_cell = 0;
    std::size_t                                        padding_count      = 0; ///< force blending
  };
} // namespace cellmech
