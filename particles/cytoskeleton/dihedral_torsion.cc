#include "particles/cytoskeleton/dihedral_torsion.h"

#include "particles/forces/tally.h"

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>

namespace cellmech::particles::cytoskeleton
{
  namespace
  {
    using Vec = Eigen::Vector3d;

    /// The taper w(s) and dw/ds.
    void
    taper_of(double s, double s_c, double &w, double &dw)
    {
      if (s >= s_c)
        {
          w  = 1;
          dw = 0;
          return;
        }
      const double x = s / s_c;
      w              = x * (2 - x);
      dw             = (2 - 2 * x) / s_c;
    }

    /// Gradients of cos(angle at the vertex) with respect to the two ends and the vertex, for the
    /// arms u (to the first end) and v (to the second end).
    void
    cosine_gradients(const Vec &u,
                     const Vec &v,
                     Vec       &g_u_end,
                     Vec       &g_vertex,
                     Vec       &g_v_end,
                     double    &c)
    {
      const double lu = u.norm(), lv = v.norm();
      const Vec    eu = u / lu, ev = v / lv;
      c        = eu.dot(ev);
      g_u_end  = (ev - c * eu) / lu;
      g_v_end  = (eu - c * ev) / lv;
      g_vertex = -(g_u_end + g_v_end);
    }
  } // namespace

  DihedralTorsion::DihedralTorsion(std::string name,
                                   double      k_torsion,
                                   double      taper_width,
                                   double      axis_cutoff_length)
      : term_name(std::move(name))
      , k(k_torsion)
      , taper(taper_width)
      , axis_cutoff(axis_cutoff_length)
  {
    if (!(axis_cutoff > 0))
      throw std::invalid_argument(term_name + ": the axis cutoff must be > 0");
    if (!(k >= 0))
      throw std::invalid_argument(term_name + ": the torsion stiffness must be >= 0");
    if (!(taper > 0 && taper < 1))
      throw std::invalid_argument(term_name + ": the taper must lie in (0, 1)");
  }

  void
  DihedralTorsion::add_dihedral(const std::array<std::uint32_t, 4> &ids, double rest_angle)
  {
    for (int p = 0; p < 4; ++p)
      for (int q = p + 1; q < 4; ++q)
        if (ids[p] == ids[q])
          throw std::invalid_argument(term_name + ": a dihedral needs four different particles");
    topology.add(ids);
    phi0.push_back(rest_angle);
  }

  std::size_t
  DihedralTorsion::remove_dihedrals_if(const std::function<bool(std::size_t)> &remove)
  {
    std::vector<char> keep(topology.size());
    for (std::size_t t = 0; t < keep.size(); ++t)
      keep[t] = !remove(t);
    std::size_t out = 0;
    for (std::size_t t = 0; t < keep.size(); ++t)
      if (keep[t])
        phi0[out++] = phi0[t];
    phi0.resize(out);
    return topology.keep_if([&](std::size_t t) { return keep[t] != 0; });
  }

  double
  DihedralTorsion::current_angle(const ParticleSystem               &system,
                                 const Box                          &box,
                                 double                              time,
                                 const std::array<std::uint32_t, 4> &ids)
  {
    double v[3][3];
    for (int k = 0; k < 3; ++k)
      {
        const auto a = system.index(ids[k + 1]), b = system.index(ids[k]);
        double     dx = system.x[a] - system.x[b], dy = system.y[a] - system.y[b],
               dz = system.z[a] - system.z[b], dv = 0;
        box.minimum_image(dx, dy, dz, dv, time);
        v[k][0] = dx, v[k][1] = dy, v[k][2] = dz;
      }
    return dihedral_angle(v[0], v[1], v[2]);
  }

  double
  DihedralTorsion::dihedral_angle(const double a_in[3], const double b_in[3], const double c_in[3])
  {
    const Vec a(a_in[0], a_in[1], a_in[2]), b(b_in[0], b_in[1], b_in[2]),
        c(c_in[0], c_in[1], c_in[2]);
    const Vec m = a.cross(b), n = b.cross(c);
    return std::atan2(b.norm() * a.dot(n), m.dot(n));
  }

  double
  DihedralTorsion::torsion_forces(double       k,
                                  double       phi0,
                                  double       s_c,
                                  const double a_in[3],
                                  const double b_in[3],
                                  const double c_in[3],
                                  double       f[4][3],
                                  double       axis_cutoff)
  {
    for (int m = 0; m < 4; ++m)
      for (int d = 0; d < 3; ++d)
        f[m][d] = 0;
    const Vec a(a_in[0], a_in[1], a_in[2]), b(b_in[0], b_in[1], b_in[2]),
        c(c_in[0], c_in[1], c_in[2]);
    const double la2 = a.squaredNorm(), lb2 = b.squaredNorm(), lc2 = c.squaredNorm();
    if (!(la2 > 0 && lb2 > 0 && lc2 > 0))
      return 0; // coincident particles: no dihedral (the bonds keep them apart)
    const Vec    m = a.cross(b), n = b.cross(c);
    const double m2 = m.squaredNorm(), n2 = n.squaredNorm(), lb = std::sqrt(lb2);
    const double s1 = m2 / (la2 * lb2), s2 = n2 / (lb2 * lc2); // sin^2 of the bond angles
    double       w1, dw1, w2, dw2;
    taper_of(s1, s_c, w1, dw1);
    taper_of(s2, s_c, w2, dw2);
    // The axis taper w_b(|b|^2 / b_c^2): kb stands for k w_b in every part below.
    double wb, dwb;
    taper_of(lb2, axis_cutoff * axis_cutoff, wb, dwb);
    const double kb  = k * wb;
    const double phi = std::atan2(lb * a.dot(n), m.dot(n));
    const double g = 1 - std::cos(phi - phi0), dg = std::sin(phi - phi0);
    const double energy = kb * g * w1 * w2;

    Vec F[4] = {Vec::Zero(), Vec::Zero(), Vec::Zero(), Vec::Zero()};
    // Torsion part, -k g' w1 w2 grad phi. w/|m|^2 by its closed form inside the taper, so the
    // product stays finite (and goes to zero with m) where m itself vanishes.
    if (m2 > 0 && n2 > 0)
      {
        const double w1_m2 = s1 >= s_c ? 1 / m2 : (2 - s1 / s_c) / (s_c * la2 * lb2);
        const double w2_n2 = s2 >= s_c ? 1 / n2 : (2 - s2 / s_c) / (s_c * lb2 * lc2);
        const Vec    d0    = -lb * w1_m2 * w2 * m; // w1 w2 dphi/dx0
        const Vec    d3    = lb * w2_n2 * w1 * n;  // w1 w2 dphi/dx3
        const double p = a.dot(b) / lb2, q = c.dot(b) / lb2;
        const Vec    d1 = -d0 - p * d0 + q * d3;
        const Vec    d2 = -d3 + p * d0 - q * d3;
        F[0] -= kb * dg * d0;
        F[1] -= kb * dg * d1;
        F[2] -= kb * dg * d2;
        F[3] -= kb * dg * d3;
      }
    // Taper parts, -k g (w1' w2 grad s1 + w1 w2' grad s2), grad s = -2 cos grad cos.
    if (dw1 != 0)
      {
        Vec    g0, g1, g2;
        double cs;
        cosine_gradients(-a, b, g0, g1, g2, cs);
        const double pre = -kb * g * dw1 * w2 * (-2 * cs);
        F[0] += pre * g0;
        F[1] += pre * g1;
        F[2] += pre * g2;
      }
    if (dw2 != 0)
      {
        Vec    g1, g2, g3;
        double cs;
        cosine_gradients(-b, c, g1, g2, g3, cs);
        const double pre = -kb * g * w1 * dw2 * (-2 * cs);
        F[1] += pre * g1;
        F[2] += pre * g2;
        F[3] += pre * g3;
      }
    // Axis taper part, -k g w1 w2 w_b' grad |b|^2 (grad = 2b on b2, -2b on b1).
    if (dwb != 0)
      {
        const Vec fb = (-k * g * w1 * w2 * dwb * 2) * b;
        F[2] += fb;
        F[1] -= fb;
      }
    for (int mm = 0; mm < 4; ++mm)
      for (int d = 0; d < 3; ++d)
        f[mm][d] = F[mm][d];
    return energy;
  }

  void
  DihedralTorsion::on_reorder(const ParticleSystem &system)
  {
    topology.refresh(system);
  }

  void
  DihedralTorsion::compute(const ForceContext &context, ForceBuffer &forces)
  {
    if (topology.needs_refresh())
      topology.refresh(context.system);
    for (std::size_t t = 0; t < topology.size(); ++t)
      {
        const auto  &idx = topology.indices(t);
        const Vec    a   = separation(context, idx[1], idx[0]);
        const Vec    b   = separation(context, idx[2], idx[1]);
        const Vec    c   = separation(context, idx[3], idx[2]);
        double       f[4][3];
        const double e =
            torsion_forces(k, phi0[t], taper, a.data(), b.data(), c.data(), f, axis_cutoff);
        for (int m = 0; m < 4; ++m)
          forces.add(idx[m], f[m][0], f[m][1], f[m][2]);
        tally_tuple<4>(context,
                       idx,
                       {{Vec::Zero(), a, Vec(a + b), Vec(a + b + c)}},
                       {{Vec(f[0][0], f[0][1], f[0][2]),
                         Vec(f[1][0], f[1][1], f[1][2]),
                         Vec(f[2][0], f[2][1], f[2][2]),
                         Vec(f[3][0], f[3][1], f[3][2])}},
                       e);
      }
  }

  void
  DihedralTorsion::write_state(io::Hdf5File &file, const std::string &group) const
  {
    topology.write(file, group + "dihedrals");
    file.write(group + "rest_angles", phi0);
  }

  void
  DihedralTorsion::read_state(const io::Hdf5File &file, const std::string &group)
  {
    topology.read(file, group + "dihedrals");
    phi0 = file.read<double>(group + "rest_angles");
    if (phi0.size() != topology.size())
      throw std::runtime_error(file.path().string() + ": " + group +
                               " rest angles do not match the dihedrals");
  }
} // namespace cellmech::particles::cytoskeleton
