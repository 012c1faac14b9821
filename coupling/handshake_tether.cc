#include "coupling/handshake_tether.h"

#include "particles/core/parameter_error.h"
#include "particles/core/random.h"
#include "particles/io/hdf5_file.h"

#include <deal.II/base/parameter_handler.h>

#include <Random123/philox.h>

#include <cmath>
#include <stdexcept>

namespace cellmech::coupling
{
  void
  TetherParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using dealii::Patterns::Double;
    prm.declare_entry("Tether stiffness",
                      "100",
                      Double(0),
                      "[force/length] k: penalty that ties each handshake particle's coarse "
                      "displacement to the finite-element displacement, for a particle at the "
                      "continuum side of the shell (scaled by 1 - alpha).");
    prm.declare_entry("Tether damping",
                      "10",
                      Double(0),
                      "[force time/length] c: the same tie on the velocities.");
    prm.declare_entry("Projection ridge",
                      "1e-2",
                      Double(0),
                      "[-] Ridge of the projection onto the finite-element space, relative to "
                      "the mean diagonal of N^T N: keeps the projection defined for nodes the "
                      "handshake particles hardly see (a membrane is a surface inside 3D cells). "
                      "0: the exact least-squares projection (every node must be resolved).");
    prm.declare_entry("Fine friction",
                      "5",
                      Double(0),
                      "[force time/length] gamma: friction on the fine part of the handshake "
                      "particles' velocities (what the finite elements cannot represent), with "
                      "its thermal noise; absorbs outgoing waves. 0: none.");
  }

  void
  TetherParameters::parse_parameters(const dealii::ParameterHandler &prm)
  {
    stiffness     = prm.get_double("Tether stiffness");
    damping       = prm.get_double("Tether damping");
    fine_friction = prm.get_double("Fine friction");
    ridge         = prm.get_double("Projection ridge");
  }

  namespace
  {
    std::vector<continuum::Vec3>
    unwrapped_positions(const particles::ParticleSystem  &s,
                        const particles::Box             &box,
                        const std::vector<std::uint32_t> &ids)
    {
      const auto                  &L = box.lengths();
      std::vector<continuum::Vec3> x;
      x.reserve(ids.size());
      for (const auto id : ids)
        {
          const std::size_t i = s.index(id);
          x.push_back({s.x[i] + s.image_x[i] * L[0],
                       s.y[i] + s.image_y[i] * L[1],
                       s.z[i] + s.image_z[i] * L[2]});
        }
      return x;
    }
  } // namespace

  HandshakeTether::HandshakeTether(const particles::ParticleSystem                &system,
                                   const particles::Box                           &box,
                                   const HandshakeZone                            &zone,
                                   std::vector<std::uint32_t>                      ids,
                                   std::vector<continuum::Vec3>                    anchor_points,
                                   const std::vector<continuum::InterpolationRow> &rows,
                                   const TetherParameters                         &parameters)
      : particle_ids(std::move(ids))
      , reference(unwrapped_positions(system, box, particle_ids))
      , anchors(anchor_points.empty() ? reference : std::move(anchor_points))
      , coarse(rows, parameters.ridge)
      , prm(parameters)
  {
    if (rows.size() != particle_ids.size() || anchors.size() != particle_ids.size())
      throw std::invalid_argument(
          "handshake tether: one anchor and one interpolation row per particle needed");
    if (box.lees_edwards_mode() != particles::LeesEdwardsMode::none)
      throw std::invalid_argument("handshake tether: no Lees-Edwards box in a coupled run");
    tether_weight.reserve(reference.size());
    for (const auto &X : reference)
      tether_weight.push_back(1 - zone.alpha(Eigen::Vector3d(X[0], X[1], X[2])));
    const auto n        = static_cast<Eigen::Index>(particle_ids.size());
    target_u            = Field3::Zero(n, 3);
    target_v            = Field3::Zero(n, 3);
    load                = Field3::Zero(n, 3);
    coarse_displacement = Field3::Zero(n, 3);
  }

  void
  HandshakeTether::set_targets(const std::vector<continuum::Vec3> &displacement,
                               const std::vector<continuum::Vec3> &velocity,
                               double                              time,
                               bool                                extrapolate_targets)
  {
    if (displacement.size() != particle_ids.size() || velocity.size() != particle_ids.size())
      throw std::invalid_argument("handshake tether: one target per handshake particle needed");
    for (std::size_t a = 0; a < particle_ids.size(); ++a)
      for (int c = 0; c < 3; ++c)
        {
          target_u(static_cast<Eigen::Index>(a), c) = displacement[a][c];
          target_v(static_cast<Eigen::Index>(a), c) = velocity[a][c];
        }
    target_time = time;
    extrapolate = extrapolate_targets;
  }

  void
  HandshakeTether::compute(const particles::ForceContext &context, particles::ForceBuffer &forces)
  {
    const auto &s = context.system;
    const auto &L = context.box.lengths();
    const auto  n = static_cast<Eigen::Index>(particle_ids.size());

    // The mismatch with the continuum of the displacements and of the velocities the other
    // dissipative forces see (Groot-Warren prediction), side by side so that one projection
    // serves both. With a ridge the projection is not exact, but on u - ubar it leaves the
    // continuum's own field alone.
    const double lead = extrapolate ? context.time - target_time : 0.0;
    RowBlock<6>  mismatch(n, 6);
    for (Eigen::Index a = 0; a < n; ++a)
      {
        const std::size_t i    = s.index(particle_ids[static_cast<std::size_t>(a)]);
        const auto       &X    = reference[static_cast<std::size_t>(a)];
        const double      u[3] = {s.x[i] + s.image_x[i] * L[0] - X[0],
                                  s.y[i] + s.image_y[i] * L[1] - X[1],
                                  s.z[i] + s.image_z[i] * L[2] - X[2]};
        const float      *v    = context.kernel_state.velocity(i);
        for (int c = 0; c < 3; ++c)
          {
            mismatch(a, c)     = u[c] - (target_u(a, c) + lead * target_v(a, c));
            mismatch(a, 3 + c) = double(v[c]) - target_v(a, c);
          }
      }
    RowBlock<6> coarse_mismatch;
    coarse.coarse_part<6>(mismatch, coarse_mismatch);

    // What the step spreads with -N P: the load g, the coarse noise of the tether damping and z of
    // the fine friction, summed, since the force on the particles is z - N P (g + noise + z).
    // The damping of the coarse mismatch, c P^T N^T B N P, and the fine friction
    // gamma (I - N P) B (I - N P) are friction matrices; each gets the noise of covariance
    // 2 kBT / dt times itself, drawn as P^T N^T B^1/2 xi and (I - N P) B^1/2 xi'. The coarse
    // noise acts on the particles only: random forces never reach the finite elements.
    const bool   thermal      = prm.kBT > 0 && context.time_step > 0;
    const bool   coarse_noise = thermal && prm.damping > 0;
    const bool   fine         = prm.fine_friction > 0 && context.time_step > 0;
    const double sigma_c = thermal ? std::sqrt(2 * prm.damping * prm.kBT / context.time_step) : 0;
    const double sigma_f =
        thermal ? std::sqrt(2 * prm.fine_friction * prm.kBT / context.time_step) : 0;
    const r123::Philox4x32::key_type key = {
        {particles::stream_key(context.seed, context.step, particles::RandomStream::handshake),
         0x48534B54u}};
    RowBlock<3> fine_z = RowBlock<3>::Zero(n, 3);
    RowBlock<3> spread_input(n, 3);
    energy = 0;
    for (Eigen::Index a = 0; a < n; ++a)
      {
        const double             beta    = tether_weight[static_cast<std::size_t>(a)];
        const Eigen::RowVector3d delta_u = coarse_mismatch.block<1, 3>(a, 0);
        const Eigen::RowVector3d delta_v = coarse_mismatch.block<1, 3>(a, 3);
        load.row(a)                      = beta * (prm.stiffness * delta_u + prm.damping * delta_v);
        energy += 0.5 * prm.stiffness * beta * delta_u.squaredNorm();
        coarse_displacement.row(a) = target_u.row(a) + lead * target_v.row(a) + delta_u;
        Eigen::RowVector3d noise   = Eigen::RowVector3d::Zero();
        if (coarse_noise || fine)
          {
            const std::uint32_t id          = particle_ids[static_cast<std::size_t>(a)];
            const auto          coarse_bits = r123::Philox4x32()({{id, 0, 0, 0}}, key);
            const auto          fine_bits   = r123::Philox4x32()({{id, 1, 0, 0}}, key);
            const double        root_beta   = std::sqrt(beta);
            for (int c = 0; c < 3; ++c)
              {
                noise[c] = sigma_c * root_beta *
                           static_cast<double>(particles::unit_variance_uniform(coarse_bits[c]));
                if (fine)
                  fine_z(a, c) =
                      -prm.fine_friction * beta * (mismatch(a, 3 + c) - delta_v[c]) +
                      sigma_f * root_beta *
                          static_cast<double>(particles::unit_variance_uniform(fine_bits[c]));
              }
          }
        spread_input.row(a) = load.row(a) + noise + fine_z.row(a);
      }
    RowBlock<3> spread;
    coarse.coarse_part<3>(spread_input, spread);

    // The tallies split the force into the tether's conservative part -N P g and the rest; the
    // extra projection for it leaves the force, and so the trajectory, as without tallies.
    RowBlock<3> conservative;
    if (context.tallies)
      coarse.coarse_part<3>(RowBlock<3>(load), conservative);
    const int ab[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
    for (Eigen::Index a = 0; a < n; ++a)
      {
        const std::size_t        i = s.index(particle_ids[static_cast<std::size_t>(a)]);
        const Eigen::RowVector3d f = fine_z.row(a) - spread.row(a);
        forces.add(i, f[0], f[1], f[2]);
        if (!context.tallies)
          continue;
        const double x[3] = {s.x[i] + s.image_x[i] * L[0],
                             s.y[i] + s.image_y[i] * L[1],
                             s.z[i] + s.image_z[i] * L[2]};
        auto        &t    = (*context.tallies)[context.bin_of ? (*context.bin_of)[i] : 0];
        for (int c = 0; c < 6; ++c)
          {
            const double f_conservative = -conservative(a, ab[c][1]);
            t.conservative[c] += x[ab[c][0]] * f_conservative;
            t.dissipative[c] += x[ab[c][0]] * (f[ab[c][1]] - f_conservative);
          }
      }
    if (context.tallies && n > 0)
      {
        // The energy is a property of the whole shell; it goes to the bin of the first particle.
        const std::size_t i0 = s.index(particle_ids.front());
        (*context.tallies)[context.bin_of ? (*context.bin_of)[i0] : 0].energy += energy;
      }
  }

  Field3
  HandshakeTether::last_tether_forces() const
  {
    RowBlock<3> spread;
    coarse.coarse_part<3>(RowBlock<3>(load), spread);
    return -spread;
  }

  void
  HandshakeTether::write_state(particles::io::Hdf5File &file, const std::string &group) const
  {
    const std::vector<double> u(target_u.data(), target_u.data() + target_u.size());
    const std::vector<double> v(target_v.data(), target_v.data() + target_v.size());
    file.write(group + "target_displacement", u);
    file.write(group + "target_velocity", v);
    file.write(group + "target_time", std::vector<double>{target_time, extrapolate ? 1.0 : 0.0});
  }

  void
  HandshakeTether::read_state(const particles::io::Hdf5File &file, const std::string &group)
  {
    const auto u = file.read<double>(group + "target_displacement");
    const auto v = file.read<double>(group + "target_velocity");
    const auto t = file.read<double>(group + "target_time");
    if (u.size() != static_cast<std::size_t>(target_u.size()) || u.size() != v.size() ||
        t.size() != 2)
      throw std::runtime_error("handshake tether: the checkpoint's handshake has another size");
    target_u    = Eigen::Map<const Field3>(u.data(), target_u.rows(), 3);
    target_v    = Eigen::Map<const Field3>(v.data(), target_v.rows(), 3);
    target_time = t[0];
    extrapolate = t[1] != 0;
  }

  void
  WindowLoadAverage::end_of_step(particles::PluginContext &)
  {
    if (steps == 0)
      {
        sum        = tether.last_load();
        coarse_sum = tether.last_coarse_displacement();
      }
    else
      {
        sum += tether.last_load();
        coarse_sum += tether.last_coarse_displacement();
      }
    energy_sum += tether.last_energy();
    for (auto &[term, part_sum] : constraints)
      part_sum += term->last_patch_part();
    ++steps;
  }

  void
  WindowLoadAverage::write_state(particles::io::Hdf5File &file, const std::string &group) const
  {
    file.write(group + "scalars",
               std::vector<double>{static_cast<double>(steps),
                                   energy_sum,
                                   static_cast<double>(sum.rows()),
                                   static_cast<double>(coarse_sum.rows())});
    std::vector<double> part_sums;
    for (const auto &constraint : constraints)
      part_sums.push_back(constraint.second);
    file.write(group + "constraint_sums", part_sums);
    file.write(group + "sum", std::vector<double>(sum.data(), sum.data() + sum.size()));
    file.write(group + "coarse_sum",
               std::vector<double>(coarse_sum.data(), coarse_sum.data() + coarse_sum.size()));
  }

  void
  WindowLoadAverage::read_state(const particles::io::Hdf5File &file, const std::string &group)
  {
    const auto s = file.read<double>(group + "scalars");
    const auto a = file.read<double>(group + "sum");
    const auto b = file.read<double>(group + "coarse_sum");
    const auto c = file.read<double>(group + "constraint_sums");
    if (s.size() != 4 || a.size() != 3 * static_cast<std::size_t>(s[2]) ||
        b.size() != 3 * static_cast<std::size_t>(s[3]) || c.size() != constraints.size())
      throw std::runtime_error(file.path().string() + ": " + group +
                               ": not a handshake load average of this scene");
    steps      = static_cast<unsigned int>(s[0]);
    energy_sum = s[1];
    sum        = Eigen::Map<const Field3>(a.data(), static_cast<Eigen::Index>(s[2]), 3);
    coarse_sum = Eigen::Map<const Field3>(b.data(), static_cast<Eigen::Index>(s[3]), 3);
    for (std::size_t k = 0; k < c.size(); ++k)
      constraints[k].second = c[k];
  }

  double
  WindowLoadAverage::mean_patch_part(const PatchConstraint &term) const
  {
    for (const auto &[averaged, part_sum] : constraints)
      if (averaged == &term)
        return steps ? part_sum / steps : term.last_patch_part();
    return 0.0;
  }

  Field3
  WindowLoadAverage::average(const Field3 &total) const
  {
    if (steps == 0)
      return Field3::Zero(static_cast<Eigen::Index>(tether.ids().size()), 3);
    return total / steps;
  }

  void
  WindowLoadAverage::reset()
  {
    steps      = 0;
    energy_sum = 0;
    for (auto &constraint : constraints)
      constraint.second = 0;
  }
} // namespace cellmech::coupling
