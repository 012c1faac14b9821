#include "coupling/coarse_projection.h"

#include <stdexcept>
#include <string>
#include <unordered_map>

namespace cellmech::coupling
{
  CoarseProjection::CoarseProjection(const std::vector<continuum::InterpolationRow> &rows,
                                     const double                                    ridge)
  {
    std::unordered_map<std::uint64_t, int> column_of;
    std::vector<Eigen::Triplet<double>>    entries;
    for (std::size_t p = 0; p < rows.size(); ++p)
      {
        if (rows[p].nodes.empty())
          throw std::invalid_argument("coupling: handshake particle " + std::to_string(p) +
                                      " lies outside the finite-element mesh");
        for (std::size_t k = 0; k < rows[p].nodes.size(); ++k)
          {
            const auto [it, added] =
                column_of.try_emplace(rows[p].nodes[k], static_cast<int>(node_names.size()));
            if (added)
              node_names.push_back(rows[p].nodes[k]);
            entries.emplace_back(static_cast<int>(p), it->second, rows[p].values[k]);
          }
      }
    N.resize(static_cast<int>(rows.size()), static_cast<int>(node_names.size()));
    N.setFromTriplets(entries.begin(), entries.end());
    Eigen::SparseMatrix<double> M = N.transpose() * N;
    if (ridge > 0)
      {
        const double shift = ridge * M.diagonal().mean();
        for (int i = 0; i < M.rows(); ++i)
          M.coeffRef(i, i) += shift;
      }
    mass.compute(M);
    // M is positive definite exactly when every node's shape function is resolved by the
    // particles (N has full column rank); a pivot near zero means a node the handshake cannot
    // see, and a projection onto it would be noise.
    if (mass.info() != Eigen::Success ||
        !(mass.vectorD().minCoeff() > 1e-10 * mass.vectorD().maxCoeff()))
      throw std::runtime_error(
          "coupling: the handshake particles do not resolve the finite-element space (N^T N is "
          "singular): too few particles in the cells at the edge of the shell; widen the "
          "handshake or coarsen the mesh there");
  }

  Eigen::MatrixXd
  CoarseProjection::solve(const Eigen::MatrixXd &r) const
  {
    return mass.solve(r);
  }

  Eigen::MatrixXd
  CoarseProjection::project(const Eigen::MatrixXd &u) const
  {
    return solve(restrict_to_nodes(u));
  }

  std::vector<unsigned int>
  CoarseProjection::particles_per_node() const
  {
    std::vector<unsigned int> count(n_nodes(), 0);
    for (int c = 0; c < N.outerSize(); ++c)
      for (Eigen::SparseMatrix<double>::InnerIterator it(N, c); it; ++it)
        ++count[static_cast<std::size_t>(it.col())];
    return count;
  }
} // namespace cellmech::coupling
