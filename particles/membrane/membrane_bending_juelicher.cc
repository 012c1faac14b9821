#include "particles/membrane/membrane_bending_juelicher.h"

#include "particles/membrane/membrane_geometry.h"

#include <cmath>
#include <deal.II/base/parameter_handler.h>

namespace cellmech::particles
{
  void
  MembraneBendingJuelicher::Parameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.declare_entry("Bending rigidity",
                      "56.29",
                      dealii::Patterns::Double(0.0),
                      "[energy] Juelicher bending rigidity kappa (default sqrt(3)/2 x 65: the "
                      "Kantor k_bending of 65 under k_b = 2 kappa / sqrt 3).");
  }

  void
  MembraneBendingJuelicher::Parameters::parse_parameters(const dealii::ParameterHandler &prm)
  {
    kappa = prm.get_double("Bending rigidity");
  }

  MembraneBendingJuelicher::MembraneBendingJuelicher(const MembraneMesh   &mesh,
                                                     const ParticleSystem &system,
                                                     const Parameters     &parameters)
      : prm(parameters)
  {
    const auto q = mesh.dihedral_ids();
    for (std::size_t k = 0; k < q.size(); ++k)
      {
        quads.add(q[k]);
        quad_vertex.push_back({{mesh.dihedrals[k][1], mesh.dihedrals[k][2]}});
      }
    const auto t = mesh.triangle_ids();
    for (std::size_t k = 0; k < t.size(); ++k)
      {
        triangles.add(t[k]);
        triangle_vertex.push_back(mesh.triangles[k]);
      }
    for (const auto id : mesh.particle_id)
      vertices.add({{id}});
    on_reorder(system);
    M.resize(mesh.n_vertices());
    A.resize(mesh.n_vertices());
    cM.resize(mesh.n_vertices());
    cA.resize(mesh.n_vertices());
  }

  void
  MembraneBendingJuelicher::compute(const ForceContext &context, ForceBuffer &forces)
  {
    std::fill(M.begin(), M.end(), 0.0);
    std::fill(A.begin(), A.end(), 0.0);
    std::array<Eigen::Vector3d, 4> dtheta, fq;
    std::array<Eigen::Vector3d, 3> darea, ft;
    // Pass 1: integrated mean curvature and area of every vertex.
    for (std::size_t k = 0; k < quads.size(); ++k)
      {
        const auto   r     = relative_positions<4>(context, quads.indices(k));
        const double theta = membrane::dihedral_angle(r, nullptr);
        const double m     = 0.25 * (r[2] - r[1]).norm() * theta;
        M[quad_vertex[k][0]] += m;
        M[quad_vertex[k][1]] += m;
      }
    for (std::size_t k = 0; k < triangles.size(); ++k)
      {
        const double a =
            membrane::triangle_area(relative_positions<3>(context, triangles.indices(k)), nullptr) /
            3;
        for (const auto v : triangle_vertex[k])
          A[v] += a;
      }
    // dU_i = cM_i dM_i + cA_i dA_i.
    const double kappa = prm.kappa, H0 = prm.H0;
    for (std::size_t v = 0; v < M.size(); ++v)
      {
        const double D = M[v] - H0 * A[v];
        cM[v]          = 4 * kappa * D / A[v];
        cA[v]          = -4 * kappa * D * H0 / A[v] - 2 * kappa * D * D / (A[v] * A[v]);
        if (context.tallies)
          tally_tuple<1>(context,
                         vertices.indices(v),
                         {{Eigen::Vector3d::Zero()}},
                         {{Eigen::Vector3d::Zero()}},
                         2 * kappa * D * D / A[v]);
      }
    // Pass 2: forces through d(l theta) of every edge and dA of every triangle.
    for (std::size_t k = 0; k < quads.size(); ++k)
      {
        const auto           &idx   = quads.indices(k);
        const auto            r     = relative_positions<4>(context, idx);
        const double          theta = membrane::dihedral_angle(r, &dtheta);
        const Eigen::Vector3d e     = r[1] - r[2];
        const double          l     = e.norm();
        const double          c     = -0.25 * (cM[quad_vertex[k][0]] + cM[quad_vertex[k][1]]);
        for (int j = 0; j < 4; ++j)
          fq[j] = c * l * dtheta[j];
        fq[1] += c * theta / l * e;
        fq[2] -= c * theta / l * e;
        membrane::add_forces<4>(forces, idx, fq);
        if (context.tallies)
          tally_tuple<4>(context, idx, r, fq, 0);
      }
    for (std::size_t k = 0; k < triangles.size(); ++k)
      {
        const auto &idx = triangles.indices(k);
        const auto  r   = relative_positions<3>(context, idx);
        membrane::triangle_area(r, &darea);
        const auto  &tv = triangle_vertex[k];
        const double c  = -(cA[tv[0]] + cA[tv[1]] + cA[tv[2]]) / 3;
        for (int j = 0; j < 3; ++j)
          ft[j] = c * darea[j];
        membrane::add_forces<3>(forces, idx, ft);
        if (context.tallies)
          tally_tuple<3>(context, idx, r, ft, 0);
      }
  }
} // namespace cellmech::particles
