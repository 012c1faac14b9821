#include "particles/cytoskeleton/angle_harmonic.h"

#include "particles/forces/tally.h"

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace cellmech::particles::cytoskeleton
{
  AngleHarmonic::AngleHarmonic(std::string name, double k_angle)
      : term_name(std::move(name))
      , k(k_angle)
  {
    if (!(k >= 0))
      throw std::invalid_argument(term_name + ": the bending stiffness must be >= 0");
  }

  void
  AngleHarmonic::add_angle(std::uint32_t end_a,
                           std::uint32_t middle,
                           std::uint32_t end_c,
                           double        rest_angle)
  {
    if (end_a == middle || end_c == middle || end_a == end_c)
      throw std::invalid_argument(term_name + ": an angle needs three different particles");
    topology.add({{end_a, middle, end_c}});
    theta0.push_back(rest_angle);
    if (weight_field)
      {
        // Without positions here: weighed at the next compute().
        angle_weights.resize(angle_weights.size() + stride(),
                             std::numeric_limits<double>::quiet_NaN());
        pending_weights = true;
      }
    else if (!angle_weights.empty())
      angle_weights.resize(angle_weights.size() + stride(), 1.0); // restored weights, no field:
                                                                  // a new angle is all particle
  }

  void
  AngleHarmonic::set_weight_field(const WeightField    &field,
                                  const ParticleSystem &system,
                                  const Box            &box,
                                  const Blending        blending)
  {
    weight_field    = field;
    blend           = blending;
    pending_weights = false;
    angle_weights = blended_weights(field, topology, system, box, all_members<3>(), name(), blend);
  }

  void
  AngleHarmonic::weigh_pending(const ParticleSystem &system, const Box &box)
  {
    // Only a checkpoint written between the add and the next compute() holds a pending weight.
    if (!weight_field)
      throw std::logic_error(name() + ": a angle waits for its weight but no weight field is set "
                                      "(set it before reading the checkpoint)");
    for (std::size_t t = 0; t < topology.size(); ++t)
      if (std::isnan(angle_weights[stride() * t]))
        weigh_tuple(
            weight_field, topology, t, system, box, all_members<3>(), name(), blend, angle_weights);
    pending_weights = false;
  }

  std::size_t
  AngleHarmonic::remove_angles_if(const std::function<bool(std::size_t)> &remove)
  {
    std::vector<char> keep(topology.size());
    for (std::size_t t = 0; t < keep.size(); ++t)
      keep[t] = !remove(t);
    std::size_t out = 0;
    for (std::size_t t = 0; t < keep.size(); ++t)
      if (keep[t])
        theta0[out++] = theta0[t];
    theta0.resize(out);
    compact_weights(
        angle_weights, [&](std::size_t t) { return keep[t] != 0; }, stride());
    return topology.keep_if([&](std::size_t t) { return keep[t] != 0; });
  }

  double
  AngleHarmonic::angle_forces(double       k,
                              double       theta0,
                              const double u_in[3],
                              const double v_in[3],
                              double       f_a[3],
                              double       f_b[3],
                              double       f_c[3])
  {
    const Eigen::Vector3d u(u_in[0], u_in[1], u_in[2]), v(v_in[0], v_in[1], v_in[2]);
    const double          lu = u.norm(), lv = v.norm();
    for (int d = 0; d < 3; ++d)
      f_a[d] = f_b[d] = f_c[d] = 0;
    if (!(lu > 0 && lv > 0))
      return 0; // coincident particles: no angle (the bond term keeps them apart)
    const Eigen::Vector3d eu = u / lu, ev = v / lv;
    const double          sin_t  = eu.cross(ev).norm();
    const double          cos_t  = eu.dot(ev);
    const double          theta  = std::atan2(sin_t, cos_t);
    const double          dth    = theta - theta0;
    const double          energy = k * dth * dth;
    // ratio = (theta - theta0) / sin theta, by its limit where both vanish together.
    constexpr double small = 1e-8;
    double           ratio;
    if (sin_t > small)
      ratio = dth / sin_t;
    else if (std::abs(dth) <= 1e-6)
      ratio = theta < 0.5 * M_PI ? 1.0 : -1.0; // theta ~ sin theta near 0, pi - theta ~ sin near pi
    else
      ratio = dth / small;
    const double          c  = 2 * k * ratio; // dU/dtheta / sin theta
    const Eigen::Vector3d fa = -c * (cos_t * eu - ev) / lu;
    const Eigen::Vector3d fc = -c * (cos_t * ev - eu) / lv;
    for (int d = 0; d < 3; ++d)
      {
        f_a[d] = fa[d];
        f_c[d] = fc[d];
        f_b[d] = -fa[d] - fc[d];
      }
    return energy;
  }

  void
  AngleHarmonic::on_reorder(const ParticleSystem &system)
  {
    topology.refresh(system);
  }

  void
  AngleHarmonic::compute(const ForceContext &context, ForceBuffer &forces)
  {
    if (topology.needs_refresh())
      topology.refresh(context.system);
    if (pending_weights)
      weigh_pending(context.system, context.box);
    const bool weighted = !angle_weights.empty();
    for (std::size_t t = 0; t < topology.size(); ++t)
      {
        const auto [a, b, c]    = topology.indices(t);
        const Eigen::Vector3d u = separation(context, a, b);
        const Eigen::Vector3d v = separation(context, c, b);
        double                fa[3], fb[3], fc[3];
        double                e = angle_forces(k, theta0[t], u.data(), v.data(), fa, fb, fc);
        if (weighted && blend == Blending::force)
          {
            std::array<Eigen::Vector3d, 3> f = {{Eigen::Vector3d(fa[0], fa[1], fa[2]),
                                                 Eigen::Vector3d(fb[0], fb[1], fb[2]),
                                                 Eigen::Vector3d(fc[0], fc[1], fc[2])}};
            e *= weigh_members<3>(f, angle_weights, t);
            forces.add(a, f[0][0], f[0][1], f[0][2]);
            forces.add(b, f[1][0], f[1][1], f[1][2]);
            forces.add(c, f[2][0], f[2][1], f[2][2]);
            tally_tuple<3>(
                context, {{b, a, c}}, {{Eigen::Vector3d::Zero(), u, v}}, {{f[1], f[0], f[2]}}, e);
            continue;
          }
        if (weighted)
          {
            const double w = angle_weights[t];
            e *= w;
            for (int d = 0; d < 3; ++d)
              {
                fa[d] *= w;
                fb[d] *= w;
                fc[d] *= w;
              }
          }
        forces.add(a, fa[0], fa[1], fa[2]);
        forces.add(b, fb[0], fb[1], fb[2]);
        forces.add(c, fc[0], fc[1], fc[2]);
        tally_tuple<3>(context,
                       {{b, a, c}},
                       {{Eigen::Vector3d::Zero(), u, v}},
                       {{Eigen::Vector3d(fb[0], fb[1], fb[2]),
                         Eigen::Vector3d(fa[0], fa[1], fa[2]),
                         Eigen::Vector3d(fc[0], fc[1], fc[2])}},
                       e);
      }
  }

  void
  AngleHarmonic::write_state(io::Hdf5File &file, const std::string &group) const
  {
    topology.write(file, group + "angles");
    file.write(group + "rest_angles", theta0);
    write_weights(file,
                  group + (blend == Blending::force ? "angle_member_weights" : "angle_weights"),
                  angle_weights);
  }

  void
  AngleHarmonic::read_state(const io::Hdf5File &file, const std::string &group)
  {
    topology.read(file, group + "angles");
    theta0 = file.read<double>(group + "rest_angles");
    if (theta0.size() != topology.size())
      throw std::runtime_error(file.path().string() + ": " + group +
                               " rest angles do not match the angles");
    angle_weights = read_blended_weights(
        file, group + "angle_weights", group + "angle_member_weights", topology.size(), 3, blend);
    // A checkpoint of an unweighted run read with a field set: its angles stay at weight 1, the
    // angles added from now on are weighed.
    if (angle_weights.empty() && weight_field)
      angle_weights.assign(stride() * topology.size(), 1.0);
    pending_weights = false;
    for (const double w : angle_weights)
      pending_weights = pending_weights || std::isnan(w);
  }
} // namespace cellmech::particles::cytoskeleton
