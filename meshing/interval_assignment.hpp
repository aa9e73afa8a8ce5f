// Interval assignment: integer numbers of mesh edges on the curves of a block decomposition,
// so that every block (kernel) can be meshed by its scheme and neighbouring blocks share their
// curves' meshes. (Mitchell, "High fidelity interval assignment", 1997; Tam & Armstrong 1993 for
// the midpoint-subdivision conditions.)
//
// A curve is a piece of a kernel boundary (a boundary piece or a cut) shared by the kernels on its
// two sides; a kernel side is a chain of curves between two logical corners. Let N_j be the sum of
// the intervals of the curves of side j of a kernel with n sides.
//  - Mapped (n = 4, transfinite interpolation): N_0 = N_2 and N_1 = N_3.
//  - Midpoint subdivision (n = 3, 5, 6; also allowed for 4): there are integers k_j >= 1
//    (intervals of the line from the kernel's centre to a point on side j) with
//    N_j = k_{j-1} + k_{j+1} (indices mod n). For n = 3 and 5 this means an even total and
//    each k_j >= 1 (for n = 3: each side at most the sum of the others minus 2); for n = 6 the
//    odd and even sides form two such triangle systems.
#pragma once
#include <vector>

namespace medmesh::meshing {

enum class KernelScheme { Mapped, Midpoint };

struct IntervalKernel {
  KernelScheme scheme = KernelScheme::Mapped;
  /// sides[j] = the curves (indices) of side j, in order around the kernel.
  std::vector<std::vector<int>> sides;
};

struct IntervalProblem {
  /// Desired (real) number of intervals of every curve, > 0 (length / target size).
  std::vector<double> target;
  /// Smallest allowed number of intervals per curve (empty: 1 for all).
  std::vector<int> min_intervals;
  /// A fixed value per curve, or -1 if free (empty: all free). Used in 3D for already meshed curves.
  std::vector<int> fixed;
  std::vector<IntervalKernel> kernels;
};

struct IntervalOptions {
  /// Stop branching after this many nodes and return the best solution found (always feasible).
  int max_branch_nodes = 200000;
};

struct IntervalSolution {
  std::vector<int> intervals;  ///< per curve, >= its minimum
  /// Objective: sum over curves of |intervals - target| / target.
  double cost = 0;
  /// For midpoint kernels, k_j per side (empty vector for mapped kernels).
  std::vector<std::vector<int>> midpoint_k;
};

/// Solves the interval assignment exactly (minimum cost among feasible integer assignments, or
/// the best one found within the branching budget).
/// \throw InvalidArgument if a curve index is out of range or a target is not positive.
/// \throw InputError if the constraints have no integer solution at all (e.g. a mapped kernel whose
///   opposite sides share no free curve and are fixed unequal); the message names the kernel.
IntervalSolution assign_intervals(const IntervalProblem& problem, const IntervalOptions& options = {});

/// The k_j of a midpoint kernel with side totals N (n = 3..6), or an empty vector if none exist.
std::vector<int> midpoint_split(const std::vector<int>& side_totals);

}  // namespace medmesh::meshing
