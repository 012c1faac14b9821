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

    const auto      K = static_cast<int>(node_names.size());
    Eigen::VectorXd natural(K);
    for (int j = 0; j < K; ++j)
      natural[j] = j;
    const Eigen::VectorXd permuted = mass.permutationP() * natural;
    std::vector<int>      factor_index(static_cast<std::size_t>(K));
    for (int j = 0; j < K; ++j)
      factor_index[static_cast<std::size_t>(permuted[j])] = j;
    const Eigen::SparseMatrix<double, Eigen::RowMajor> by_rows = N;
    n_row_start.assign(1, 0);
    for (int p = 0; p < by_rows.outerSize(); ++p)
      {
        for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(by_rows, p); it; ++it)
          {
            n_node.push_back(factor_index[static_cast<std::size_t>(it.col())]);
            n_value.push_back(it.value());
          }
        n_row_start.push_back(static_cast<int>(n_node.size()));
      }
    const Eigen::SparseMatrix<double> L = mass.matrixL();
    l_column_start.assign(1, 0);
    for (int j = 0; j < K; ++j)
      {
        for (Eigen::SparseMatrix<double>::InnerIterator it(L, j); it; ++it)
          if (it.row() > j)
            {
              l_row.push_back(static_cast<int>(it.row()));
              l_value.push_back(it.value());
            }
        l_column_start.push_back(static_cast<int>(l_row.size()));
      }
    inverse_pivot = mass.vectorD().cwiseInverse();
  }

  // The steps of SimplicialLDLT::solve on N^T x in the same order (so the same sums), each on
  // whole rows: r = N^T x, L y = r, y /= D, L^T z = y, out = N z.
  template <int W>
  void
  CoarseProjection::coarse_part(const RowBlock<W> &x, RowBlock<W> &out) const
  {
    using Row     = Eigen::Matrix<double, 1, W>;
    const auto  n = static_cast<int>(n_row_start.size()) - 1;
    const auto  K = static_cast<int>(inverse_pivot.size());
    RowBlock<W> r = RowBlock<W>::Zero(K, W);
    for (int p = 0; p < n; ++p)
      for (int k = n_row_start[p]; k < n_row_start[p + 1]; ++k)
        r.row(n_node[k]).noalias() += n_value[k] * x.row(p);
    for (int j = 0; j < K; ++j)
      {
        const Row rj = r.row(j);
        for (int k = l_column_start[j]; k < l_column_start[j + 1]; ++k)
          r.row(l_row[k]).noalias() -= l_value[k] * rj;
      }
    for (int j = 0; j < K; ++j)
      r.row(j) *= inverse_pivot[j];
    for (int j = K - 1; j >= 0; --j)
      {
        Row sum = r.row(j);
        for (int k = l_column_start[j]; k < l_column_start[j + 1]; ++k)
          sum.noalias() -= l_value[k] * r.row(l_row[k]);
        r.row(j) = sum;
      }
    out.resize(n, W);
    for (int p = 0; p < n; ++p)
      {
        Row sum = Row::Zero();
        for (int k = n_row_start[p]; k < n_row_start[p + 1]; ++k)
          sum.noalias() += n_value[k] * r.row(n_node[k]);
        out.row(p) = sum;
      }
  }

  template void
  CoarseProjection::coarse_part<3>(const RowBlock<3> &, RowBlock<3> &) const;
  template void
  CoarseProjection::coarse_part<6>(const RowBlock<6> &, RowBlock<6> &) const;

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
