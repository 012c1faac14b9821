#include "particles/bodies/rigid_body.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cellmech::particles
{
  PrescribedMotion
  PrescribedMotion::fixed()
  {
    return PrescribedMotion();
  }

  PrescribedMotion
  PrescribedMotion::constant_velocity(const Eigen::Vector3d &velocity)
  {
    PrescribedMotion m;
    m.kind   = Kind::constant_velocity;
    m.vector = velocity;
    return m;
  }

  PrescribedMotion
  PrescribedMotion::sinusoid(const Eigen::Vector3d &amplitude, double frequency)
  {
    PrescribedMotion m;
    m.kind      = Kind::sinusoid;
    m.vector    = amplitude;
    m.frequency = frequency;
    return m;
  }

  PrescribedMotion
  PrescribedMotion::path(std::vector<double> times, std::vector<Eigen::Vector3d> displacements)
  {
    if (times.size() != displacements.size() || times.empty())
      throw std::invalid_argument("a path needs as many times as points, at least one");
    for (std::size_t k = 1; k < times.size(); ++k)
      if (!(times[k] > times[k - 1]))
        throw std::invalid_argument("path times must increase strictly");
    PrescribedMotion m;
    m.kind   = Kind::path;
    m.times  = std::move(times);
    m.points = std::move(displacements);
    return m;
  }

  Eigen::Vector3d
  PrescribedMotion::displacement(double t) const
  {
    switch (kind)
      {
        case Kind::fixed:
          return Eigen::Vector3d::Zero();
        case Kind::constant_velocity:
          return vector * t;
        case Kind::sinusoid:
          return vector * std::sin(2 * M_PI * frequency * t);
        case Kind::path:
          {
            if (t <= times.front())
              return points.front();
            if (t >= times.back())
              return points.back();
            const auto   it = std::upper_bound(times.begin(), times.end(), t);
            const auto   k  = static_cast<std::size_t>(it - times.begin());
            const double s  = (t - times[k - 1]) / (times[k] - times[k - 1]);
            return (1 - s) * points[k - 1] + s * points[k];
          }
      }
    return Eigen::Vector3d::Zero();
  }

  Eigen::Vector3d
  PrescribedMotion::velocity(double t) const
  {
    switch (kind)
      {
        case Kind::fixed:
          return Eigen::Vector3d::Zero();
        case Kind::constant_velocity:
          return vector;
        case Kind::sinusoid:
          return vector * (2 * M_PI * frequency * std::cos(2 * M_PI * frequency * t));
        case Kind::path:
          {
            if (t < times.front() || t >= times.back() || times.size() < 2)
              return Eigen::Vector3d::Zero();
            const auto it = std::upper_bound(times.begin(), times.end(), t);
            const auto k  = static_cast<std::size_t>(it - times.begin());
            return (points[k] - points[k - 1]) / (times[k] - times[k - 1]);
          }
      }
    return Eigen::Vector3d::Zero();
  }

  RigidBody::RigidBody(std::string                name,
                       std::vector<std::uint32_t> members,
                       ParticleSystem            &system,
                       PrescribedMotion           law,
                       const Eigen::Vector3d     &pivot,
                       double                     t0)
      : body_name(std::move(name))
      , member_ids(std::move(members))
      , motion(std::move(law))
      , pivot_point(pivot)
      , start_time(t0)
  {
    reference.reserve(member_ids.size());
    for (const auto member : member_ids)
      {
        if (member >= system.size())
          throw std::invalid_argument("rigid body '" + body_name + "' names a missing particle");
        const auto i = system.index(member);
        reference.emplace_back(system.x[i], system.y[i], system.z[i]);
        system.set_mobility(i, Mobility::driven);
      }
  }

  void
  RigidBody::place(ParticleSystem &system, const Box &box, KernelState &k, double t) const
  {
    const Eigen::Vector3d d = motion.displacement(t - start_time);
    const Eigen::Vector3d v = motion.velocity(t - start_time);
    for (std::size_t m = 0; m < member_ids.size(); ++m)
      {
        const auto i = system.index(member_ids[m]);
        double x = reference[m][0] + d[0], y = reference[m][1] + d[1], z = reference[m][2] + d[2];
        double vx = v[0];
        int    ix = 0, iy = 0, iz = 0;
        box.wrap(x, y, z, vx, ix, iy, iz, t);
        system.x[i]       = x;
        system.y[i]       = y;
        system.z[i]       = z;
        system.image_x[i] = ix;
        system.image_y[i] = iy;
        system.image_z[i] = iz;
        system.vx[i]      = v[0];
        system.vy[i]      = v[1];
        system.vz[i]      = v[2];
        k.set_velocity(i, v[0], v[1], v[2], member_ids[m]);
        k.set_position(i, x, y, z, system.species[i]);
      }
  }

  void
  RigidBody::record_load(const ParticleSystem &system, double t)
  {
    const Eigen::Vector3d d = motion.displacement(t - start_time);
    const Eigen::Vector3d c = pivot_point + d;
    total_force.setZero();
    total_torque.setZero();
    for (std::size_t m = 0; m < member_ids.size(); ++m)
      {
        const auto i = system.index(member_ids[m]);
        // Most of a tool's particles touch nothing: a zero force adds nothing to either sum
        // (bit for bit), and skipping it spares the conversions and the cross product.
        if ((system.force.fx[i] | system.force.fy[i] | system.force.fz[i]) == 0)
          continue;
        const Eigen::Vector3d f(system.force.x(i), system.force.y(i), system.force.z(i));
        total_force += f;
        total_torque += (reference[m] + d - c).cross(f);
      }
  }
} // namespace cellmech::particles
