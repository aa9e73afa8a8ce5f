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
//
// Method (interval_assignment.cpp): mapped sides made of one curve each are merged by union-find
// (their curves get one value); the remaining constraints are linear rows with small integer
// coefficients over the merged curves ("classes") and the midpoint k_j. The objective is separable
// and convex; restricted to integers it is the piecewise-linear interpolation at the integers next
// to the targets, which the LP represents exactly by bounded segment variables. Every connected
// component of the constraint graph is solved by branch and bound on a bounded dual simplex (dense
// tableau, sparse pivots, warm started at every node, best bound first with plunging), so the
// result is the integer optimum unless the branching budget runs out; then the best solution found
// is returned with a proven lower bound (IntervalSolution::optimal, lower_bound).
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

/// How a curve's deviation from its target is charged.
enum class IntervalObjective {
  Relative,  ///< |n - t| / t: exact piecewise-linear model, proven optima (the default)
  /// Stretch: n / t - 1 when refined, t / n - 1 when coarsened. Symmetric in the ratio, so a short
  /// and a long curve forced equal meet near the geometric mean of their targets instead of at
  /// the short one's. Modelled piecewise-linearly at the integers next to each target and at
  /// factors of 1.5 away from it (so "optimal" is with respect to that model). Used by the quad
  /// mesher.
  Stretch,
  /// The stretch squared: convex in the ratio on both sides, so that an excess forced on a chain
  /// of curves (a total fixed from outside) is shared out among them instead of put on the one
  /// with the largest target, as a linear cost would. Modelled at the integers next to each target
  /// and at factors of 1.5 below and above it (up to 12x). Used with fixed totals (kernel_intervals.hpp).
  StretchSquared,
};

struct IntervalOptions {
  IntervalObjective objective = IntervalObjective::Relative;
  /// Stop branching after this many nodes per connected component of the constraints and return
  /// the best solution found (always feasible; `optimal` false, `lower_bound` proven). If no
  /// solution was found by then, the search goes on until it finds one or proves there is none
  /// (the search box is finite). Default 1000: 0.1-0.3 s for a 2000-curve decomposition on the
  /// 2-core build machine, proven within 0.15 % of the optimum on the random test decompositions
  /// (the parity conditions are what is left open); raise it for proven optima.
  int max_branch_nodes = 1000;
  /// Rounds of Gomory mixed-integer cuts at the root of each component (0: none). Cuts tighten
  /// the lower bound of the parity conditions but make the tableau dense; worth it only for
  /// components of at most a few hundred rows. Default 0.
  int gomory_rounds = 0;
  /// Largest number of intervals of a curve and of a midpoint k_j: the search box (the LP needs
  /// finite bounds). Default 100000; solutions beyond it are not considered.
  int max_intervals = 100000;
  /// Branch-and-bound nodes per component after which a search that has found no solution gives
  /// up (IntervalInfeasible, "no integer solution found within N branch nodes"): the box is finite
  /// but far too large to exhaust, and a ribbed disc's sweep source face searched past 300 s.
  /// Default 100000.
  long max_search_nodes = 100000;
};

struct IntervalSolution {
  std::vector<int> intervals;  ///< per curve, >= its minimum
  /// Objective: sum over curves of the deviation (IntervalOptions::objective) from the target.
  double cost = 0;
  /// For midpoint kernels, k_j per side (empty vector for mapped kernels), from midpoint_split.
  std::vector<std::vector<int>> midpoint_k;
  /// True if the cost is proven minimal (the branching budget was not exhausted).
  bool optimal = true;
  /// A proven lower bound of the minimum cost (equals cost, up to 1e-9, when optimal).
  double lower_bound = 0;
  /// Branch-and-bound nodes solved (LP relaxations), over all components.
  int branch_nodes = 0;
};

/// Solves the interval assignment exactly (minimum cost among feasible integer assignments, or
/// the best one found within the branching budget). The result is checked against every
/// constraint in integer arithmetic before it is returned.
/// \pre target.size() = number of curves; min_intervals and fixed empty or of that size;
///   min_intervals >= 1; fixed -1 or in [min, max_intervals]; a mapped kernel has 4 sides, a
///   midpoint kernel 3..6; no side is empty. A curve may appear in any number of kernels and
///   several times in one kernel.
/// \throw InvalidArgument if a precondition is violated (curve index out of range, a target not
///   positive and finite, a bad side count).
/// \throw InputError if the constraints have no integer solution at all (e.g. a mapped kernel whose
///   opposite sides share no free curve and are fixed unequal); the message names the kernel.
/// \throw InternalError if the checked result violates a constraint (a bug).
IntervalSolution assign_intervals(const IntervalProblem& problem, const IntervalOptions& options = {});

/// The k_j of a midpoint kernel with side totals N (n = 3..6), or an empty vector if none exist.
/// The k_j are unique for n = 3, 5 and 6 (the circulant system N_j = k_{j-1} + k_{j+1} is singular
/// only for n = 4); for n = 4 it returns the most balanced pair on each axis (|k_1 - k_3| <= 1,
/// |k_0 - k_2| <= 1, the larger one first).
/// \throw InvalidArgument if side_totals.size() is not in 3..6.
std::vector<int> midpoint_split(const std::vector<int>& side_totals);

}  // namespace medmesh::meshing
