#pragma once
// Bending by the discrete mean curvature of Juelicher (J. Phys. II France 6, 1996):
//   U = 2 kappa sum_i (M_i - H0 A_i)^2 / A_i,   M_i = 1/4 sum_{edges ij} l_ij theta_ij,
//   A_i = 1/3 sum of the areas of the triangles at i,
// theta_ij the angle between the outward normals at edge ij. M_i / A_i is the mean curvature at
// vertex i, so a sphere of any radius has U -> 8 pi kappa (Helfrich, H0 = 0) as the mesh is
// refined. H0 is the spontaneous mean curvature (0: a flat membrane is stress-free).

#include "particles/core/topology.h"
#include "particles/forces/force_term.h"
#include "particles/membrane/membrane_mesh.h"

#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::particles
{
  class MembraneBendingJuelicher : public ForceTerm
  {
  public:
    struct Parameters
    {
      double kappa = 1;
      double H0    = 0;

      /// Declares Bending rigidity in the current subsection (the scene's `Membrane`), with
      /// Table 1 values as defaults.
      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(const dealii::ParameterHandler &prm);
    };

    MembraneBendingJuelicher(const MembraneMesh   &mesh,
                             const ParticleSystem &system,
                             const Parameters     &parameters);

    std::string
    name() const override
    {
      return "membrane bending juelicher";
    }
    const char *
    timer_section() const override
    {
      return "membrane";
    }
    void
    compute(const ForceContext &context, ForceBuffer &forces) override;
    void
    on_reorder(const ParticleSystem &system) override
    {
      quads.refresh(system);
      triangles.refresh(system);
      vertices.refresh(system);
    }

  private:
    Parameters                                prm;
    Topology<4>                               quads;
    Topology<3>                               triangles;
    Topology<1>                               vertices;
    std::vector<std::array<std::uint32_t, 2>> quad_vertex; ///< mesh vertices of each quad's edge
    std::vector<std::array<std::uint32_t, 3>> triangle_vertex;
    std::vector<double>                       M, A, cM, cA; ///< per mesh vertex
  };
} // namespace cellmech::particles
