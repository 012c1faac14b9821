// Holding-pipette aspiration of a finite-element body: suction pressure Delta P on the surface
// inside the pipette mouth, frictionless penalty contact with the rim and the inner wall. The
// aspirated length is compared with Theret et al. 1988, L / R_p = 3 Phi Delta P / (2 pi E).
// Units: um, nN, s (pressure in kPa = nN/um^2); the scene's Units/Mapping only says what each
// result is in the particle model's simulation units (the *_sim figures).
#include "cases/common/continuum_setup.h"
#include "cases/common/errors.h"
#include "cases/common/experiment.h"
#include "cases/common/plotting.h"
#include "cases/common/result_sink.h"
#include "cases/common/scene_units.h"
#include "continuum/mpi_environment.h"
#include "continuum/viscoelastic_solid.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/utilities.h>

#include <cmath>
#include <sstream>

#ifndef CELLMECH_SOURCE_DIR
#define CELLMECH_SOURCE_DIR "."
#endif

namespace cellmech
{
  class ContinuumAspirationExperiment : public Experiment
  {
  public:
    void
    declare_parameters(dealii::ParameterHandler &prm) const override
    {
      continuum::Parameters::declare_parameters(prm);
      prm.enter_subsection("Aspiration");
      prm.declare_entry("Pipette radius", "1", dealii::Patterns::Double(), "[um] inner radius R_p");
      prm.declare_entry(
          "Wall thickness", "1", dealii::Patterns::Double(), "[um] pipette wall (rim width)");
      prm.declare_entry("Suction pressures",
                        "0.05, 0.1, 0.2",
                        dealii::Patterns::List(dealii::Patterns::Double(), 1),
                        "[kPa] Delta P values, applied in increasing order (one load step each)");
      prm.declare_entry("Hold time",
                        "0",
                        dealii::Patterns::Double(0),
                        "[s] time at each pressure (viscoelastic bodies creep into the pipette)");
      continuum::declare_contact_gap_parameter(prm);
      prm.declare_entry("Pipette lip",
                        "flat",
                        dealii::Patterns::Selection("flat|rounded"),
                        "[-] flat: rim plane only (Theret's geometry); rounded: capsule lip of "
                        "radius wall/2 and the inner wall, one smooth contact normal");
      prm.declare_entry("Penalty factor",
                        "20",
                        dealii::Patterns::Double(),
                        "[-] contact penalty = factor * E_instantaneous / h at the mouth");
      prm.declare_entry(
          "Theret Phi", "2.1", dealii::Patterns::Double(), "[-] wall function of Theret et al.");
      prm.declare_entry(
          "Write fields", "true", dealii::Patterns::Bool(), "[-] fields at the last pressure");
      prm.leave_subsection();
    }

    void
    parse_parameters(dealii::ParameterHandler &prm) override
    {
      continuum_setup::parse_solid(prm, solid);
      units.parse_parameters(prm);
      prm.enter_subsection("Aspiration");
      radius         = prm.get_double("Pipette radius");
      wall           = prm.get_double("Wall thickness");
      hold_time      = prm.get_double("Hold time");
      penalty_factor = prm.get_double("Penalty factor");
      linearized     = continuum::contact_gap_is_linearized(prm);
      rounded_lip    = prm.get("Pipette lip") == "rounded";
      phi            = prm.get_double("Theret Phi");
      write_fields   = prm.get_bool("Write fields");
      pressures      = dealii::Utilities::string_to_double(
          dealii::Utilities::split_string_list(prm.get("Suction pressures")));
      prm.leave_subsection();
      if (!(radius > 0))
        throw InputError("Aspiration/Pipette radius: must be positive");
      if (solid.geometry.shape == "ball" && !(radius < solid.geometry.ball_radius))
        throw InputError("Aspiration/Pipette radius: R_p = " + std::to_string(radius) +
                         " um is not smaller than the cell radius " +
                         std::to_string(solid.geometry.ball_radius) + " um");
      if (solid.geometry.shape == "block" &&
          !(2 * (radius + wall) <
            std::min(solid.geometry.block_max[0] - solid.geometry.block_min[0],
                     solid.geometry.block_max[1] - solid.geometry.block_min[1])))
        throw InputError("Aspiration/Pipette radius: the pipette (R_p + wall) does not fit on the "
                         "block's top face");
      if (!(wall > 0))
        throw InputError("Aspiration/Wall thickness: must be positive");
      if (pressures.empty())
        throw InputError("Aspiration/Suction pressures: at least one pressure");
      for (std::size_t i = 0; i < pressures.size(); ++i)
        if (!(pressures[i] > 0) || (i > 0 && !(pressures[i] > pressures[i - 1])))
          throw InputError("Aspiration/Suction pressures: must be positive and increasing");
      if (!(penalty_factor > 0))
        throw InputError("Aspiration/Penalty factor: must be positive");
    }

    void
    run(RunContext &context) override
    {
      continuum::ensure_mpi_initialized();
      const bool            ball = solid.geometry.shape == "ball";
      const continuum::Vec3 apex = continuum_setup::top_apex(solid);
      const double          cx = apex[0], cy = apex[1];
      // The rim sits where the undeformed surface crosses r = R_p.
      const double mouth_z =
          ball ? solid.geometry.ball_center[2] +
                     std::sqrt(solid.geometry.ball_radius * solid.geometry.ball_radius -
                               radius * radius)
               : solid.geometry.block_max[2];
      const double E_long = solid.material.long_term_young_modulus();

      continuum::ViscoelasticSolid body(solid, MPI_COMM_WORLD);
      body.set_failure_state_path((context.results.directory() / "last_good_state.h5").string());
      continuum_setup::hold_body(body, solid);
      // Piecewise-constant suction: step i holds pressures[i] on [i, i+1) * step time.
      const double       step_time = hold_time > 0 ? hold_time : 1.0;
      continuum::Pipette pip;
      pip.axis_point     = {cx, cy, mouth_z};
      pip.mouth_z        = mouth_z;
      pip.inner_radius   = radius;
      pip.wall_thickness = wall;
      pip.linearized     = linearized;
      pip.lip     = rounded_lip ? continuum::Pipette::Lip::rounded : continuum::Pipette::Lip::flat;
      pip.penalty = continuum_setup::contact_penalty(solid, penalty_factor);
      pip.boundary_ids     = {continuum_setup::loaded_boundary(solid)};
      const auto levels    = pressures;
      pip.suction_pressure = [levels, step_time](double t) {
        const auto i = static_cast<std::size_t>(std::floor(t / step_time));
        return levels[std::min(i, levels.size() - 1)];
      };
      body.set_pipette(pip);
      body.setup();

      CsvTable csv = context.results.open_csv(
          "aspiration.csv",
          {"time_s", "delta_p_kPa", "aspirated_length_um", "theret_length_um", "theret_ratio"});
      double last_length = 0, last_ratio = 0, worst = 0;
      // Creep under the first pressure of a one-branch (standard linear) solid: the aspirated
      // length follows the shear creep compliance J(t) (correspondence principle; exact for an
      // incompressible body, whose Theret length is proportional to 1/G), so L(t) / L(t_end)
      // against J(t) / J(t_end) measures the time integration alone: Theret's geometric factor
      // and the mesh's cancel in the ratio.
      const bool          creep_reference = hold_time > 0 && solid.material.branches.size() == 1;
      std::vector<double> creep_times, creep_lengths;
      for (std::size_t i = 0; i < pressures.size(); ++i)
        {
          // A new pressure acts from the start of its step; sample once at its end (elastic) or
          // ten times over the hold (viscoelastic).
          const double       t_end   = (i + 1) * step_time;
          const unsigned int samples = hold_time > 0 ? 10 : 1;
          body.advance_to(t_end - 1e-9 * step_time, step_time / samples, [&](double t) {
            const double dp     = pressures[i];
            const double length = body.evaluate({apex}).displacement[0][2];
            const double theret = 3 * phi * dp * radius / (2 * M_PI * E_long);
            csv.add_row({t, dp, length, theret, length / theret});
            last_length = length;
            last_ratio  = length / theret;
            if (creep_reference && i == 0)
              {
                creep_times.push_back(t);
                creep_lengths.push_back(length);
              }
          });
          worst = std::max(worst, std::abs(last_ratio - 1));
          context.results.set_result("theret_ratio_" + std::to_string(i + 1), last_ratio);
          set_si_result(context.results,
                        units,
                        "aspirated_length_" + std::to_string(i + 1),
                        last_length,
                        "um");
          body.advance_to(t_end);
        }
      csv.close();
      if (creep_reference && creep_lengths.size() >= 2)
        {
          const double G_inf = solid.material.long_term_shear_modulus;
          const double G_0   = G_inf + solid.material.branches[0].shear_modulus;
          const double tau   = solid.material.branches[0].relaxation_time;
          // J(t) = 1/G_inf - (1/G_inf - 1/G_0) exp(-t / tau_c), retardation tau_c = tau G_0/G_inf.
          const auto compliance = [&](const double t) {
            return 1 / G_inf - (1 / G_inf - 1 / G_0) * std::exp(-t * G_inf / (G_0 * tau));
          };
          double shape_error = 0;
          for (std::size_t k = 0; k < creep_times.size(); ++k)
            shape_error =
                std::max(shape_error,
                         std::abs(creep_lengths[k] / creep_lengths.back() -
                                  compliance(creep_times[k]) / compliance(creep_times.back())));
          context.results.set_result("creep_shape_error", shape_error);
          context.results.set_result("creep_growth", creep_lengths.back() / creep_lengths.front());
          context.results.set_result(
              "creep_growth_sls", compliance(creep_times.back()) / compliance(creep_times.front()));
        }
      if (write_fields)
        body.output_results((context.results.directory() / "fields").string(), "aspiration");
      set_si_result(context.results, units, "aspirated_length", last_length, "um");
      context.results.set_result("theret_ratio", last_ratio);
      context.results.set_result("theret_ratio_max_deviation", worst);
      set_si_result(context.results, units, "young_modulus_input", E_long, "kPa");
      set_si_result(context.results, units, "rim_force", -body.pipette_rim_force()[2], "nN");
      set_si_result(context.results, units, "suction_pressure", pressures.back(), "kPa");
      context.results.set_result("dofs", static_cast<double>(body.n_dofs()));
      std::ostringstream line;
      line << "Aspirated length " << last_length << " um at Delta P = " << pressures.back()
           << " kPa; Theret ratio " << last_ratio << " (largest deviation over the pressures "
           << worst << ")";
      context.results.add_headline(line.str());
      draw_plots(std::filesystem::path(CELLMECH_SOURCE_DIR) /
                     "cases/continuum_aspiration/plot_continuum_aspiration.py",
                 context.results.directory(),
                 context.quiet);
    }

  private:
    continuum::Parameters solid;
    particles::Units      units;
    double                radius = 1, wall = 1, hold_time = 0, penalty_factor = 20, phi = 2.1;
    std::vector<double>   pressures;
    bool                  write_fields = true;
    bool                  linearized   = true;
    bool                  rounded_lip  = false;
  };

  CELLMECH_REGISTER_EXPERIMENT(
      ContinuumAspirationExperiment,
      "continuum_aspiration",
      "Holding-pipette aspiration of a finite-element block or ball; aspirated "
      "length against Theret et al. 1988.")
} // namespace cellmech
