// Continuum-only indentation: a rigid cone pressed at constant speed into a viscoelastic (or
// elastic) block or ball by frictionless penalty contact. The force-depth curve goes through the
// same Sneddon fit as the particle indentation case. Units: um, nN, s (pressure in kPa); the
// scene's Units/Mapping only says what each result is in the particle model's simulation units
// (the *_sim figures, to set next to a particle run's).
#include "cases/analysis/sneddon_fit.h"
#include "cases/common/continuum_setup.h"
#include "cases/common/errors.h"
#include "cases/common/experiment.h"
#include "cases/common/plotting.h"
#include "cases/common/result_sink.h"
#include "cases/common/scene_units.h"
#include "continuum/mpi_environment.h"
#include "continuum/viscoelastic_solid.h"

#include <deal.II/base/parameter_handler.h>

#include <cmath>
#include <sstream>

#ifndef CELLMECH_SOURCE_DIR
#define CELLMECH_SOURCE_DIR "."
#endif

namespace cellmech
{
  class ContinuumIndentationExperiment : public Experiment
  {
  public:
    void
    declare_parameters(dealii::ParameterHandler &prm) const override
    {
      continuum::Parameters::declare_parameters(prm);
      prm.enter_subsection("Indentation");
      prm.declare_entry(
          "Half angle", "70", dealii::Patterns::Double(), "[deg] cone half-angle alpha");
      prm.declare_entry(
          "Maximum depth", "1", dealii::Patterns::Double(), "[um] final indentation depth");
      prm.declare_entry("Speed", "1", dealii::Patterns::Double(), "[um/s] indentation speed");
      prm.declare_entry("Steps", "20", dealii::Patterns::Integer(1), "[-] recorded load steps");
      continuum::declare_contact_gap_parameter(prm);
      prm.declare_entry("Penalty factor",
                        "20",
                        dealii::Patterns::Double(),
                        "[-] contact penalty = factor * E_instantaneous / h at the tip");
      prm.declare_entry(
          "Fit depth min", "0.4", dealii::Patterns::Double(), "[um] Sneddon fit window start");
      prm.declare_entry(
          "Fit depth max", "0.8", dealii::Patterns::Double(), "[um] Sneddon fit window end");
      prm.declare_entry("Write fields",
                        "true",
                        dealii::Patterns::Bool(),
                        "[-] displacement, strain, stress at the final depth to HDF5 + XDMF");
      prm.leave_subsection();
    }

    void
    parse_parameters(dealii::ParameterHandler &prm) override
    {
      continuum_setup::parse_solid(prm, solid);
      units.parse_parameters(prm);
      prm.enter_subsection("Indentation");
      half_angle     = prm.get_double("Half angle") * M_PI / 180.0;
      max_depth      = prm.get_double("Maximum depth");
      speed          = prm.get_double("Speed");
      steps          = prm.get_integer("Steps");
      penalty_factor = prm.get_double("Penalty factor");
      linearized     = continuum::contact_gap_is_linearized(prm);
      fit_min        = prm.get_double("Fit depth min");
      fit_max        = prm.get_double("Fit depth max");
      write_fields   = prm.get_bool("Write fields");
      prm.leave_subsection();
      if (!(half_angle > 0 && half_angle < M_PI / 2))
        throw InputError("Indentation/Half angle: must lie in (0, 90) degrees");
      if (!(max_depth > 0))
        throw InputError("Indentation/Maximum depth: must be positive");
      if (!(speed > 0))
        throw InputError("Indentation/Speed: must be positive");
      if (!(penalty_factor > 0))
        throw InputError("Indentation/Penalty factor: must be positive");
      if (!(fit_min >= 0 && fit_max > fit_min && fit_max <= max_depth))
        throw InputError(
            "Indentation/Fit depth max: the window [min, max] must lie inside (0, Maximum depth]");
    }

    void
    run(RunContext &context) override
    {
      continuum::ensure_mpi_initialized();
      // Surface and tip: top face of the block (z = max) or top of the ball.
      const continuum::Vec3 tip    = continuum_setup::top_apex(solid);
      const double          nu     = solid.material.long_term_poisson_ratio();
      const double          E_long = solid.material.long_term_young_modulus();
      const double          E_inst = solid.material.instantaneous_young_modulus();

      continuum::ViscoelasticSolid body(solid, MPI_COMM_WORLD);
      body.set_failure_state_path((context.results.directory() / "last_good_state.h5").string());
      continuum_setup::hold_body(body, solid);
      continuum::ConeIndenter cone;
      cone.half_angle   = half_angle;
      cone.linearized   = linearized;
      cone.penalty      = continuum_setup::contact_penalty(solid, penalty_factor);
      cone.boundary_ids = {continuum_setup::loaded_boundary(solid)};
      cone.apex         = [tip, v = speed](double t) {
        return continuum::Vec3{tip[0], tip[1], tip[2] - v * t};
      };
      body.set_indenter(cone);
      body.setup();

      CsvTable            csv = context.results.open_csv("indentation.csv",
                                              {"time_s", "depth_um", "force_nN", "surface_uz_um"});
      std::vector<double> depth{0.0}, force{0.0};
      csv.add_row({0, 0, 0, 0});
      const double t_end = max_depth / speed;
      body.advance_to(t_end, t_end / steps, [&](double t) {
        const double f  = -body.indenter_force()[2];
        const double uz = body.evaluate({tip}).displacement[0][2];
        depth.push_back(speed * t);
        force.push_back(f);
        csv.add_row({t, speed * t, f, uz});
      });
      csv.close();
      if (write_fields)
        body.output_results((context.results.directory() / "fields").string(), "indentation");

      // Elastic solids: E directly. Viscoelastic: the apparent modulus at this speed, between the
      // long-term and instantaneous ones.
      const auto fit = analysis::fit_sneddon_cone(depth, force, half_angle, nu, fit_min, fit_max);
      auto      &r   = context.results;
      set_si_result(r, units, "young_modulus", fit.young_modulus, "kPa");
      set_si_result(r, units, "young_modulus_stderr", fit.young_modulus_stderr, "kPa");
      set_si_result(r, units, "young_modulus_two_point", fit.young_modulus_two_point, "kPa");
      set_si_result(r, units, "young_modulus_input_long_term", E_long, "kPa");
      set_si_result(r, units, "young_modulus_input_instantaneous", E_inst, "kPa");
      r.set_result("sneddon_ratio", fit.young_modulus / E_long);
      set_si_result(r, units, "max_force", force.back(), "nN");
      set_si_result(r, units, "max_depth", depth.back(), "um");
      context.results.set_result("dofs", static_cast<double>(body.n_dofs()));
      std::ostringstream line;
      line << "Sneddon fit: E = " << fit.young_modulus << " kPa (input E = " << E_long
           << " kPa, ratio " << fit.young_modulus / E_long << "), max force " << force.back()
           << " nN";
      context.results.add_headline(line.str());
      draw_plots(std::filesystem::path(CELLMECH_SOURCE_DIR) /
                     "cases/continuum_indentation/plot_continuum_indentation.py",
                 context.results.directory(),
                 context.quiet);
    }

  private:
    continuum::Parameters solid;
    particles::Units      units;
    double       half_angle = 70 * M_PI / 180, max_depth = 1, speed = 1, penalty_factor = 20;
    double       fit_min = 0.4, fit_max = 0.8;
    unsigned int steps        = 20;
    bool         write_fields = true;
    bool         linearized   = true;
  };

  CELLMECH_REGISTER_EXPERIMENT(
      ContinuumIndentationExperiment,
      "continuum_indentation",
      "Rigid cone into a finite-element viscoelastic block or ball (penalty contact); "
      "Young's modulus by the Sneddon fit.")
} // namespace cellmech
