#pragma once
// The split of the handshake particles' motion into a coarse part, the finite-element field
// that fits it best, and a fine part, the rest (bridging-scale decomposition, Wagner & Liu 2003):
//   coarse coefficients  c = P u,  P = (N^T N)^-1 N^T,   coarse part  N P u,   fine part  u - N P
//   u,
// with N the interpolation matrix of the finite-element space at the particles' reference
// positions (continuum::ViscoelasticSolid::interpolation_rows) and u one 3-vector per particle.
// N is fixed (reference positions), so M = N^T N is factorised once. The projection reproduces
// any field of the finite-element space on the handshake particles (P N c = c), and
// I - N P is a symmetric idempotent, which makes the fine friction and its noise an exact
// fluctuation-dissipation pair.

#include "continuum/viscoelastic_solid.h"

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <cstdint>
#include <vector>

namespace cellmech::coupling
{
  /// One 3-vector per row (particles or nodes).
  using Field3 = Eigen::Matrix<double, Eigen::Dynamic, 3>;
  /// W values per particle side by side (row-major): the layout of the tether's per-step
  /// operator, which handles all W columns of a row together.
  template <int W>
  using RowBlock = Eigen::Matrix<double, Eigen::Dynamic, W, Eigen::RowMajor>;

  class CoarseProjection
  {
  public:
    /// `rows`: N at the handshake particles. Throws std::invalid_argument for a row without
    /// nodes (a point outside the mesh) and std::runtime_error when N^T N is singular (a node
    /// that too few particles see).
    /// With `ridge` > 0 the normal matrix is N^T N + ridge * mean(diag N^T N) I: the nodes the
    /// particles hardly see (a membrane patch is a surface inside three-dimensional cells) are
    /// then pulled to zero instead of making the matrix singular. Used on a mismatch u - N u_h
    /// (HandshakeTether), a ridge keeps every field of the finite-element space that the
    /// continuum itself holds exact.
    explicit CoarseProjection(const std::vector<continuum::InterpolationRow> &rows,
                              double                                          ridge = 0);

    std::size_t
    n_points() const
    {
      return static_cast<std::size_t>(N.rows());
    }
    std::size_t
    n_nodes() const
    {
      return static_cast<std::size_t>(N.cols());
    }
    /// The global node names of the columns (InterpolationRow::nodes).
    const std::vector<std::uint64_t> &
    nodes() const
    {
      return node_names;
    }

    /// c = (N^T N)^-1 N^T u: one row per node. Any number of 3-column blocks side by side.
    Eigen::MatrixXd
    project(const Eigen::MatrixXd &u) const;
    /// N c: one row per particle.
    Eigen::MatrixXd
    interpolate(const Eigen::MatrixXd &c) const
    {
      return N * c;
    }
    /// N^T f: one row per node.
    Eigen::MatrixXd
    restrict_to_nodes(const Eigen::MatrixXd &f) const
    {
      return N.transpose() * f;
    }
    /// (N^T N)^-1 r for node vectors r.
    Eigen::MatrixXd
    solve(const Eigen::MatrixXd &r) const;
    /// u - N P u.
    Eigen::MatrixXd
    fine_part(const Eigen::MatrixXd &u) const
    {
      return u - interpolate(project(u));
    }
    /// N P x, the coarse part of W columns at once: the same arithmetic as
    /// interpolate(project(x)), bit for bit, but every nonzero of N and of the factor is read
    /// once for all W columns (Eigen's sparse triangular solve sweeps the factor once per
    /// column, four times slower for the tether's 6 + 3 columns per particle step). W = 3 or 6.
    template <int W>
    void
    coarse_part(const RowBlock<W> &x, RowBlock<W> &out) const;

    /// Particles per node of the finite-element space (the number of nonzeros of each column of
    /// N), for the report of how well the handshake resolves the coarse field.
    std::vector<unsigned int>
    particles_per_node() const;

  private:
    std::vector<std::uint64_t>                         node_names;
    Eigen::SparseMatrix<double>                        N;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> mass;

    // coarse_part()'s copies: N by rows with its columns in the factor's (fill-reducing) node
    // order, and the factor L D L^T of that order, L by columns without its unit diagonal.
    std::vector<int>    n_row_start, n_node;
    std::vector<double> n_value;
    std::vector<int>    l_column_start, l_row;
    std::vector<double> l_value;
    Eigen::VectorXd     inverse_pivot;
  };
} // namespace cellmech::coupling
