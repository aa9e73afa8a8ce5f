// Interval assignment by branch and bound on an LP relaxation (Mitchell 1997, "High fidelity
// interval assignment": integer programme with a relative-deviation objective; Tam & Armstrong
// 1993 for the midpoint-subdivision conditions).
//
// Reduction. A mapped kernel whose opposite sides are one curve each says n_a = n_b: such curves
// are merged by union-find into classes (one unknown x_c per class, minimum = largest minimum,
// fixed values must agree). Every other condition is a row  sum_c a_c x_c - sum k = rhs  with small
// integer coefficients (the same curve may appear on both sides: its coefficients cancel), where
// the k are the midpoint unknowns k_j >= 1 (N_j - k_{j-1} - k_{j+1} = 0). Classes that appear in
// no row simply take their best integer value; the others are split into connected components,
// solved independently.
//
// Objective. f_c(x) = sum_{i in c} |x - t_i| / t_i is convex; on the integers it equals its
// piecewise-linear interpolation with breakpoints at floor(t_i), ceil(t_i) (between two such
// integers no t_i lies, so f_c is linear there). The LP writes x_c = lo_c + sum of segment
// variables s in [0, length] with the slopes as costs; convexity makes this exact, and a bound
// lo <= x_c <= hi becomes bounds on the segments. So the LP relaxation is as tight as possible
// for a separable objective, and integral LP optima are integer optima.
//
// LP. A bounded dual simplex on a dense tableau (rows are few and sparse: pivots touch only the
// nonzeros of the pivot row and column). Every variable has finite bounds (max_intervals), so any
// basis is made dual feasible by putting each nonbasic variable at the bound its reduced cost
// asks for: the start basis is the artificial one (artificials fixed at 0, dual simplex drives
// them out: no phase 1), and each branch-and-bound node warm starts from the previous tableau after
// changing bounds. Bland's rule takes over after many iterations, so it cannot cycle.
//
// Branch and bound. Best bound first with plunging (after a branching the nearer child is solved
// next, which finds incumbents early and keeps the warm start cheap), pruned by the incumbent.
// Branching is on the most fractional class value; when all class values are integer the kernels
// are checked exactly (midpoint_split); if a parity condition fails, the branch is on a fractional
// k. Optional Gomory mixed-integer cuts at the root (IntervalOptions::gomory_rounds) tighten the
// bound of the parity conditions. The budget (max_branch_nodes per component) bounds the work;
// when it runs out the best solution is returned with the smallest bound of the open nodes, so
// the gap cost - lower_bound is proven (0.05-0.15 % on random 2000-curve decompositions).
//
// Gives up only after max_search_nodes without a solution. All variables live in the finite box [min, max_intervals], every branching
// splits the box of one integer variable into two strictly smaller ones, so the tree is finite
// and the complete search finds an integer solution in the box whenever one exists, or proves
// there is none (then InputError). The budget only ends the optimisation: while no solution is
// known the search goes on past it, stopping at the first solution. When is there one? Without
// fixed curves, exactly when the LP is feasible: the rows are homogeneous and the lower bounds
// positive, so D z for a rational LP solution z with common denominator D is an integer solution
// (A(Dz) = 0, Dz >= z >= min), and the box contains it if max_intervals is large enough. (Doubling
// an integer solution that ignores the parities makes every parity hold, the same argument with
// D = 2.) With fixed curves a parity can be impossible (a triangle fixed to 3, 3, 3) and the
// search proves it.
#include "meshing/interval_assignment.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <utility>

#include "core/errors.hpp"
#include "core/union_find.hpp"

namespace medmesh::meshing {

namespace {

constexpr double kTol = 1e-9;    // primal/dual feasibility
constexpr double kPivTol = 1e-9; // smallest usable pivot
constexpr double kIntTol = 1e-6; // integrality of LP values

// ------------------------------------------------------------------ bounded dual simplex
// Tableau form: for each row r, x_{basic[r]} = val[r] - sum_j T[r][j] (x_{slot[j]} - current).
// Variables 0..n-1 are structural, n..n+m-1 the artificials (fixed at 0).
class DualSimplex {
 public:
  DualSimplex(int rows, int cols, const std::vector<double>& a, const std::vector<double>& rhs,
              std::vector<double> cost, std::vector<double> lb, std::vector<double> ub)
      : m_(rows), n_(cols), m0_(rows), t_(a), val_(rows), basic_(rows), slot_(cols), where_(cols + rows),
        d_(cost), lb_(std::move(lb)), ub_(std::move(ub)), x_(cols + rows, 0.0), cost_(std::move(cost)) {
    cost_.resize(n_ + m_, 0.0);
    lb_.resize(n_ + m_, 0.0);
    ub_.resize(n_ + m_, 0.0);
    for (int j = 0; j < n_; ++j) {
      slot_[j] = j;
      where_[j] = j;
      x_[j] = d_[j] < 0 ? ub_[j] : lb_[j];
    }
    for (int r = 0; r < m_; ++r) {
      basic_[r] = n_ + r;
      where_[n_ + r] = -(r + 1);
      double v = rhs[r];
      for (int j = 0; j < n_; ++j) v -= t_[idx(r, j)] * x_[j];
      val_[r] = v;
    }
  }

  void set_bounds(int v, double lo, double hi) {
    if (lb_[v] == lo && ub_[v] == hi) return;
    lb_[v] = lo;
    ub_[v] = hi;
    const int j = where_[v];
    if (j < 0) return;  // basic: the dual simplex restores feasibility
    double nv = x_[v];
    if (d_[j] > kTol) nv = lo;
    else if (d_[j] < -kTol) nv = hi;
    else nv = std::clamp(nv, lo, hi);
    move_nonbasic(j, nv - x_[v]);
  }

  /// Returns 1 optimal, 0 infeasible, -1 iteration limit (numerical trouble).
  int solve() {
    const long bland_after = 50 + 20L * (m_ + n_);
    const long limit = 1000 + 200L * (m_ + n_);
    std::vector<int> nz;
    for (long it = 0; it < limit; ++it) {
      const bool bland = it > bland_after;
      int r = -1;
      double worst = kTol;
      for (int i = 0; i < m_; ++i) {
        const int v = basic_[i];
        const double inf = std::max(lb_[v] - val_[i], val_[i] - ub_[v]);
        if (inf <= kTol) continue;
        if (bland ? (r < 0 || v < basic_[r]) : inf > worst) {
          r = i;
          worst = inf;
        }
      }
      if (r < 0) return 1;
      const int leave = basic_[r];
      const bool up = val_[r] < lb_[leave];  // the leaving variable must increase
      const double target = up ? lb_[leave] : ub_[leave];
      int q = -1;
      double best_ratio = std::numeric_limits<double>::infinity(), best_alpha = 0;
      for (int j = 0; j < n_; ++j) {
        const int v = slot_[j];
        if (lb_[v] == ub_[v]) continue;
        const double alpha = t_[idx(r, j)];
        if (std::abs(alpha) < kPivTol) continue;
        const bool can_inc = x_[v] < ub_[v] - kTol, can_dec = x_[v] > lb_[v] + kTol;
        // x_B changes by -alpha * dx_j: increasing x_j raises x_B iff alpha < 0.
        const bool inc_ok = can_inc && ((alpha < 0) == up);
        const bool dec_ok = can_dec && ((alpha > 0) == up);
        if (!inc_ok && !dec_ok) continue;
        const double dj = inc_ok ? std::max(0.0, d_[j]) : std::max(0.0, -d_[j]);
        const double ratio = dj / std::abs(alpha);
        bool take;
        if (q < 0) take = true;
        else if (ratio < best_ratio - 1e-12) take = true;
        else if (ratio <= best_ratio + 1e-12)
          take = bland ? v < slot_[q] : std::abs(alpha) > std::abs(best_alpha);
        else take = false;
        if (take) {
          q = j;
          best_ratio = ratio;
          best_alpha = alpha;
        }
      }
      if (q < 0) return 0;
      const double alpha = t_[idx(r, q)];
      move_nonbasic(q, (val_[r] - target) / alpha);
      pivot(r, q, target, nz);
    }
    return -1;
  }

  /// Adds Gomory mixed-integer cuts from the rows whose basic variable is a fractional
  /// structural variable (all structural variables are integer in some optimal solution: the
  /// k's, and the segments filled in order). A cut is derived from the current tableau row with
  /// the current bounds, so it is valid for the whole subtree below this bound state (at the root:
  /// globally). Returns the number of cuts added; the LP must be re-solved after.
  int add_gomory_cuts(int max_cuts) {
    struct Cut {
      std::vector<double> row;
      double score;
    };
    std::vector<Cut> cuts;
    for (int r = 0; r < m_; ++r) {
      const int v = basic_[r];
      if (v >= n_) continue;  // artificial or cut slack
      const double f0 = val_[r] - std::floor(val_[r]);
      if (f0 < 0.01 || f0 > 0.99) continue;
      std::vector<double> row(n_, 0.0);
      bool ok = true;
      double gmax = 0, gmin = std::numeric_limits<double>::infinity();
      for (int j = 0; j < n_ && ok; ++j) {
        const int w = slot_[j];
        const double t = t_[idx(r, j)];
        if (t == 0 || lb_[w] == ub_[w]) continue;
        const bool at_lb = std::abs(x_[w] - lb_[w]) <= kTol, at_ub = std::abs(x_[w] - ub_[w]) <= kTol;
        if (!at_lb && !at_ub) {
          ok = false;
          break;
        }
        const double a = at_lb ? t : -t;  // x_B + sum a_j y_j = val, y_j = distance from the bound
        double g;
        if (w < n_ + m0_) {
          const double fj = a - std::floor(a);
          g = fj <= f0 ? fj / f0 : (1 - fj) / (1 - f0);
        } else {
          g = a >= 0 ? a / f0 : -a / (1 - f0);
        }
        if (g < 1e-12) continue;
        gmax = std::max(gmax, g);
        gmin = std::min(gmin, g);
        row[j] = at_lb ? -g : g;  // s = -1 + sum g_j y_j
      }
      if (!ok || gmax == 0 || gmax > 1e6 * gmin || gmax > 1e6) continue;
      cuts.push_back({std::move(row), std::min(f0, 1 - f0)});
    }
    std::sort(cuts.begin(), cuts.end(), [](const Cut& a, const Cut& b) { return a.score > b.score; });
    if (static_cast<int>(cuts.size()) > max_cuts) cuts.resize(max_cuts);
    for (Cut& c : cuts) {
      const int v = n_ + static_cast<int>(lb_.size()) - n_;  // next variable id
      t_.insert(t_.end(), c.row.begin(), c.row.end());
      val_.push_back(-1.0 + 1e-9);  // a hair weaker than the exact cut, for rounding
      basic_.push_back(v);
      where_.push_back(-(m_ + 1));
      lb_.push_back(0);
      ub_.push_back(std::numeric_limits<double>::infinity());
      x_.push_back(0);
      cost_.push_back(0);
      ++m_;
    }
    return static_cast<int>(cuts.size());
  }

  int rows() const { return m_; }

  double value(int v) const { return where_[v] >= 0 ? x_[v] : val_[-where_[v] - 1]; }
  double objective() const {
    double z = 0;
    for (int v = 0; v < n_; ++v) z += cost_[v] * value(v);
    return z;
  }

 private:
  std::size_t idx(int r, int j) const { return static_cast<std::size_t>(r) * n_ + j; }

  void move_nonbasic(int j, double delta) {
    if (delta == 0) return;
    x_[slot_[j]] += delta;
    for (int i = 0; i < m_; ++i) {
      const double a = t_[idx(i, j)];
      if (a != 0) val_[i] -= a * delta;
    }
  }

  // Entering slot q (already moved so that the leaving variable sits at `target`) becomes basic
  // in row r; the leaving variable takes slot q.
  void pivot(int r, int q, double target, std::vector<int>& nz) {
    const int enter = slot_[q], leave = basic_[r];
    const double p = t_[idx(r, q)];
    double* row = &t_[idx(r, 0)];
    nz.clear();
    for (int j = 0; j < n_; ++j) {
      if (j == q) continue;
      if (row[j] != 0) {
        row[j] /= p;
        if (std::abs(row[j]) < 1e-14) row[j] = 0;
        else nz.push_back(j);
      }
    }
    row[q] = 1.0 / p;
    for (int i = 0; i < m_; ++i) {
      if (i == r) continue;
      double* ri = &t_[idx(i, 0)];
      const double f = ri[q];
      if (f == 0) continue;
      for (int j : nz) {
        ri[j] -= f * row[j];
        if (std::abs(ri[j]) < 1e-14) ri[j] = 0;
      }
      ri[q] = -f / p;
    }
    const double dq = d_[q];
    if (dq != 0) {
      for (int j : nz) d_[j] -= dq * row[j];
    }
    d_[q] = -dq / p;
    val_[r] = x_[enter];
    x_[leave] = target;
    basic_[r] = enter;
    where_[enter] = -(r + 1);
    slot_[q] = leave;
    where_[leave] = q;
  }

  int m_, n_, m0_;  // rows (growing with cuts), columns, rows without cuts
  std::vector<double> t_, val_;
  std::vector<int> basic_, slot_, where_;
  std::vector<double> d_, lb_, ub_, x_, cost_;
};

// ------------------------------------------------------------------ problem reduction

/// A linear row over classes (coefficient map) and midpoint k's: sum a_c x_c - sum k = rhs.
struct Row {
  std::vector<std::pair<int, int>> coef;  // (class, coefficient), nonzero
  std::vector<int> kvars;                 // global k indices with coefficient -1 each
  long long rhs = 0;
  int kernel = -1;
};

struct ClassInfo {
  std::vector<double> targets;
  int lo = 1;
  int fixed = -1;
  IntervalObjective objective = IntervalObjective::Relative;
};

/// The stretch of a curve meshed with x intervals instead of t: x / t - 1 when refined, t / x - 1
/// when coarsened. Symmetric in the ratio, so a short curve and a long one forced equal meet
/// near the geometric mean of their targets (a relative |x - t| / t would sacrifice the long one).
double stretch(double x, double t) { return x >= t ? x / t - 1 : t / x - 1; }
double deviation(IntervalObjective o, double x, double t) {
  switch (o) {
    case IntervalObjective::Stretch: return stretch(x, t);
    case IntervalObjective::StretchSquared: return stretch(x, t) * stretch(x, t);
    default: return std::abs(x - t) / t;
  }
}

double class_cost(const ClassInfo& c, long long x) {
  double f = 0;
  for (double t : c.targets) f += deviation(c.objective, static_cast<double>(x), t);
  return f;
}

/// Best integer value of a class with no constraint: the minimum of a convex function.
int best_free_value(const ClassInfo& c, int cap) {
  if (c.fixed >= 0) return c.fixed;
  std::vector<long long> cand{c.lo};
  for (double t : c.targets) {
    cand.push_back(static_cast<long long>(std::floor(t)));
    cand.push_back(static_cast<long long>(std::ceil(t)));
  }
  long long best = c.lo;
  double bc = class_cost(c, best);
  for (long long v : cand) {
    v = std::clamp<long long>(v, c.lo, cap);
    const double f = class_cost(c, v);
    if (f < bc - 1e-15 || (f <= bc + 1e-15 && v < best)) {
      best = v;
      bc = f;
    }
  }
  return static_cast<int>(best);
}

std::string kernel_name(int k) { return "interval assignment: kernel " + std::to_string(k); }

/// Exact check of one kernel given integer curve values.
bool kernel_ok(const IntervalKernel& k, const std::vector<int>& n) {
  std::vector<int> tot;
  for (const auto& side : k.sides) {
    long long s = 0;
    for (int c : side) s += n[c];
    if (s > std::numeric_limits<int>::max()) return false;
    tot.push_back(static_cast<int>(s));
  }
  if (k.scheme == KernelScheme::Mapped) return tot[0] == tot[2] && tot[1] == tot[3];
  return !midpoint_split(tot).empty();
}

// ------------------------------------------------------------------ one component

struct Component {
  std::vector<int> classes;  // global class ids
  std::vector<int> rows;     // indices into rows
  std::vector<int> kvars;    // global k ids
  std::vector<int> kernels;  // kernels whose rows are here (for exact checks and messages)
};

struct BnbResult {
  bool found = false;
  bool gave_up = false;  // no solution within IntervalOptions::max_search_nodes
  std::vector<int> value;  // per component class
  double cost = 0, bound = 0;
  bool optimal = true;
};

class ComponentSolver {
 public:
  ComponentSolver(const Component& comp, const std::vector<Row>& rows, const std::vector<ClassInfo>& info,
                  const IntervalProblem& problem, const std::vector<int>& curve_class, int cap, int cut_rounds)
      : comp_(comp), rows_(rows), info_(info), problem_(problem), curve_class_(curve_class), cap_(cap),
        cut_rounds_(cut_rounds) {
    const int nc = static_cast<int>(comp.classes.size());
    std::map<int, int> local_class, local_k;
    for (int i = 0; i < nc; ++i) local_class[comp.classes[i]] = i;
    for (int i = 0; i < static_cast<int>(comp.kvars.size()); ++i) local_k[comp.kvars[i]] = i;
    // Columns: segments of free classes, then k's.
    std::vector<double> cost, lb, ub;
    seg_begin_.assign(nc + 1, 0);
    base_.assign(nc, 0);
    std::vector<std::vector<int>> class_cols(nc);
    for (int i = 0; i < nc; ++i) {
      seg_begin_[i] = static_cast<int>(seg_from_.size());
      const ClassInfo& c = info[comp.classes[i]];
      if (c.fixed >= 0) {
        base_[i] = c.fixed;
        continue;
      }
      base_[i] = c.lo;
      std::vector<long long> bp{c.lo, cap};
      // Breakpoints at the integers next to each target and, below it where the stretch is
      // curved, at halvings of the target (a convex piecewise-linear model of the cost).
      for (double t : c.targets) {
        for (double v : {std::floor(t), std::ceil(t)})
          if (v > c.lo && v < cap) bp.push_back(static_cast<long long>(v));
        if (c.objective == IntervalObjective::Relative) continue;  // |x - t| / t is linear away from t
        for (double v = std::floor(t / 1.5); v > c.lo; v = std::floor(v / 1.5))
          if (v < cap) bp.push_back(static_cast<long long>(v));
        // The squared stretch is curved above the target too: at factors of 1.5 up to 12.
        if (c.objective == IntervalObjective::StretchSquared)
          for (double v = std::ceil(1.5 * t), f = 1.5; f < 12 && v < cap; f *= 1.5, v = std::ceil(f * t))
            if (v > c.lo) bp.push_back(static_cast<long long>(v));
      }
      std::sort(bp.begin(), bp.end());
      bp.erase(std::unique(bp.begin(), bp.end()), bp.end());
      for (std::size_t s = 0; s + 1 < bp.size(); ++s) {
        const double len = static_cast<double>(bp[s + 1] - bp[s]);
        seg_from_.push_back(static_cast<int>(bp[s]));
        seg_len_.push_back(static_cast<int>(bp[s + 1] - bp[s]));
        cost.push_back((class_cost(c, bp[s + 1]) - class_cost(c, bp[s])) / len);
        lb.push_back(0);
        ub.push_back(len);
      }
      base_cost_ += class_cost(c, c.lo);
    }
    seg_begin_[nc] = static_cast<int>(seg_from_.size());
    kcol0_ = static_cast<int>(cost.size());
    for (std::size_t i = 0; i < comp.kvars.size(); ++i) {
      cost.push_back(0);
      lb.push_back(1);
      ub.push_back(cap);
    }
    const int n = static_cast<int>(cost.size());
    const int m = static_cast<int>(comp.rows.size());
    std::vector<double> a(static_cast<std::size_t>(m) * n, 0.0), rhs(m, 0.0);
    for (int r = 0; r < m; ++r) {
      const Row& row = rows[comp.rows[r]];
      double b = static_cast<double>(row.rhs);
      for (auto [cls, co] : row.coef) {
        const int i = local_class.at(cls);
        b -= static_cast<double>(co) * base_[i];
        for (int s = seg_begin_[i]; s < seg_begin_[i + 1]; ++s) a[static_cast<std::size_t>(r) * n + s] += co;
      }
      for (int k : row.kvars) a[static_cast<std::size_t>(r) * n + kcol0_ + local_k.at(k)] -= 1;
      rhs[r] = b;
    }
    fresh_ = [m, n, a = std::move(a), rhs = std::move(rhs), cost = std::move(cost), lb = std::move(lb),
              ub = std::move(ub)] { return std::make_unique<DualSimplex>(m, n, a, rhs, cost, lb, ub); };
    lp_ = fresh_();
  }

  BnbResult run(int& budget, int& nodes_total, long max_search_nodes) {
    const int nc = static_cast<int>(comp_.classes.size());
    const int nk = static_cast<int>(comp_.kvars.size());
    struct Node {
      std::vector<int> lo, hi;  // classes then k's
      double bound;
    };
    Node root;
    root.lo.resize(nc + nk);
    root.hi.resize(nc + nk);
    for (int i = 0; i < nc; ++i) {
      const ClassInfo& c = info_[comp_.classes[i]];
      root.lo[i] = c.fixed >= 0 ? c.fixed : c.lo;
      root.hi[i] = c.fixed >= 0 ? c.fixed : cap_;
    }
    for (int i = 0; i < nk; ++i) {
      root.lo[nc + i] = 1;
      root.hi[nc + i] = cap_;
    }
    root.bound = -std::numeric_limits<double>::infinity();
    // Best bound first, plunging: after a branching the nearer child is solved next (warm start,
    // early incumbents); when a plunge ends, the open node with the smallest bound is taken.
    std::vector<Node> open;  // heap on bound (smallest on top)
    auto heap_less = [](const Node& x, const Node& y) { return x.bound > y.bound; };
    std::optional<Node> next = std::move(root);
    BnbResult res;
    double best = std::numeric_limits<double>::infinity();
    bool budget_out = false;
    double open_bound = std::numeric_limits<double>::infinity();  // bound of unexplored nodes
    std::vector<int> ivals(problem_.target.size(), 0);
    int nodes_total_here = 0;
    long searched = 0;  // nodes solved in this component
    bool retry_next = false;  // `next` is a node solved again on a fresh tableau
    while (next || !open.empty()) {
      Node node;
      const bool again = retry_next;
      retry_next = false;
      if (next) {
        node = std::move(*next);
        next.reset();
      } else {
        std::pop_heap(open.begin(), open.end(), heap_less);
        node = std::move(open.back());
        open.pop_back();
      }
      if (node.bound >= best - 1e-9) continue;
      if (budget <= 0 && res.found) {
        budget_out = true;
        open_bound = node.bound;
        for (const Node& o : open) open_bound = std::min(open_bound, o.bound);
        break;
      }
      if (!res.found && searched >= max_search_nodes) {
        res.gave_up = true;
        break;
      }
      --budget;
      ++nodes_total;
      ++searched;
      apply(node.lo, node.hi);
      int st = lp_->solve();
      if (st == -1) {
        // The tableau is never refactorised: on trouble start again from the exact data.
        lp_ = fresh_();
        apply(node.lo, node.hi);
        st = lp_->solve();
      }
      if (st == -1) throw InternalError("interval assignment: the LP did not converge");
      if (st == 0) continue;
      double z = base_cost_ + lp_->objective();
      if (nodes_total_here++ == 0 && cut_rounds_ > 0) {
        // Cut rounds at the root: the parity conditions leave half-integral k's that cost nothing
        // in the LP; Gomory cuts from those rows charge the cheapest repair and tighten the bound
        // (they are dense, so later pivots get slower: off by default).
        const int row_cap = 4 * lp_->rows() + 50;
        for (int round = 0; round < cut_rounds_ && lp_->rows() < row_cap; ++round) {
          if (lp_->add_gomory_cuts(row_cap - lp_->rows()) == 0) break;
          st = lp_->solve();
          if (st != 1) throw InternalError("interval assignment: the LP failed after cuts");
          const double z2 = base_cost_ + lp_->objective();
          const bool small = z2 - z < 1e-6 * (1 + std::abs(z));
          z = z2;
          if (small) break;
        }
      }
      if (z >= best - 1e-9) continue;
      // Class values; most fractional one.
      int br = -1;
      double brv = 0, brf = 0;
      std::vector<int> xi(nc);
      for (int i = 0; i < nc; ++i) {
        const double v = class_value(i);
        const double f = std::abs(v - std::round(v));
        xi[i] = static_cast<int>(std::llround(v));
        if (f > kIntTol && f > brf) {
          br = i;
          brv = v;
          brf = f;
        }
      }
      if (br < 0) {
        if (integer_feasible(xi, ivals)) {
          double c = 0;
          for (int i = 0; i < nc; ++i) c += class_cost(info_[comp_.classes[i]], xi[i]);
          if (c < best) {
            best = c;
            res.found = true;
            res.value = xi;
          }
          continue;
        }
        // A parity fails: branch on a fractional k (there is one, or the LP would be integral).
        for (int i = 0; i < nk; ++i) {
          const double v = lp_->value(kcol0_ + i);
          const double f = std::abs(v - std::round(v));
          if (f > kIntTol && f > brf) {
            br = nc + i;
            brv = v;
            brf = f;
          }
        }
        // An integral LP point satisfies every row with integer k >= 1, so the exact check
        // cannot fail there unless the LP went numerically wrong.
        if (br < 0) {
          if (again) throw InternalError("interval assignment: LP and exact check disagree");
          // Rounding noise of the tableau: solve this node again from the exact data.
          lp_ = fresh_();
          retry_next = true;
          next = std::move(node);
          continue;
        }
      }
      Node down = node, upn = node;
      down.hi[br] = static_cast<int>(std::floor(brv));
      upn.lo[br] = static_cast<int>(std::floor(brv)) + 1;
      down.bound = upn.bound = z;
      const bool up_first = brv - std::floor(brv) >= 0.5;
      const bool down_ok = down.hi[br] >= down.lo[br], up_ok = upn.lo[br] <= upn.hi[br];
      auto push = [&](Node&& child) {
        open.push_back(std::move(child));
        std::push_heap(open.begin(), open.end(), heap_less);
      };
      if (up_first) {
        if (up_ok) next = std::move(upn);
        if (down_ok) (next ? push(std::move(down)) : (void)(next = std::move(down)));
      } else {
        if (down_ok) next = std::move(down);
        if (up_ok) (next ? push(std::move(upn)) : (void)(next = std::move(upn)));
      }
    }
    if (res.found) {
      res.cost = best;
      res.optimal = !budget_out;
      res.bound = budget_out ? std::min(best, open_bound) : best;
    }
    return res;
  }

 private:
  void apply(const std::vector<int>& lo, const std::vector<int>& hi) {
    const int nc = static_cast<int>(comp_.classes.size());
    for (int i = 0; i < nc; ++i) {
      for (int s = seg_begin_[i]; s < seg_begin_[i + 1]; ++s) {
        const double from = seg_from_[s], len = seg_len_[s];
        lp_->set_bounds(s, std::clamp(lo[i] - from, 0.0, len), std::clamp(hi[i] - from, 0.0, len));
      }
    }
    for (std::size_t i = 0; i < comp_.kvars.size(); ++i)
      lp_->set_bounds(kcol0_ + static_cast<int>(i), lo[nc + i], hi[nc + i]);
  }

  double class_value(int i) const {
    double v = base_[i];
    for (int s = seg_begin_[i]; s < seg_begin_[i + 1]; ++s) v += lp_->value(s);
    return v;
  }

  // Exact check of the component's conditions at integer class values: mapped rows as integer
  // equations (the two rows of a mapped kernel may lie in different components), midpoint
  // kernels by midpoint_split (all their rows share the k's, so they are in one component, and
  // every curve of theirs belongs to a class of the component or is fixed).
  bool integer_feasible(const std::vector<int>& xi, std::vector<int>& ivals) const {
    for (std::size_t i = 0; i < comp_.classes.size(); ++i) {
      if (xi[i] < info_[comp_.classes[i]].lo) return false;
    }
    std::map<int, int> local;
    for (std::size_t i = 0; i < comp_.classes.size(); ++i) local[comp_.classes[i]] = xi[i];
    for (int r : comp_.rows) {
      const Row& row = rows_[r];
      if (!row.kvars.empty()) continue;
      long long s = 0;
      for (auto [cls, co] : row.coef) s += static_cast<long long>(co) * local.at(cls);
      if (s != row.rhs) return false;
    }
    for (int k : comp_.kernels) {
      const IntervalKernel& ker = problem_.kernels[k];
      if (ker.scheme != KernelScheme::Midpoint) continue;
      for (const auto& side : ker.sides)
        for (int c : side) {
          const int cls = curve_class_[c];
          auto it = local.find(cls);
          ivals[c] = it != local.end() ? it->second : std::max(info_[cls].fixed, 1);
        }
      if (!kernel_ok(ker, ivals)) return false;
    }
    return true;
  }

  const Component& comp_;
  const std::vector<Row>& rows_;
  const std::vector<ClassInfo>& info_;
  const IntervalProblem& problem_;
  const std::vector<int>& curve_class_;
  int cap_;
  int cut_rounds_;
  std::vector<int> seg_begin_, seg_from_, seg_len_, base_;
  int kcol0_ = 0;
  double base_cost_ = 0;
  std::unique_ptr<DualSimplex> lp_;
  std::function<std::unique_ptr<DualSimplex>()> fresh_;
};

}  // namespace

std::vector<int> midpoint_split(const std::vector<int>& side_totals) {
  const int n = static_cast<int>(side_totals.size());
  if (n < 3 || n > 6) throw InvalidArgument("midpoint_split: a midpoint kernel has 3 to 6 sides");
  const auto& N = side_totals;
  std::vector<long long> k(n);
  auto triangle = [](long long a, long long b, long long c, long long out[3]) {
    // a = y + z, b = x + z, c = x + y  (x opposite a): x = (b + c - a) / 2.
    const long long s = a + b + c;
    if (s % 2 != 0) return false;
    out[0] = s / 2 - a;
    out[1] = s / 2 - b;
    out[2] = s / 2 - c;
    return true;
  };
  if (n == 3) {
    // N_0 = k_2 + k_1: k_0 is "opposite" N_0.
    long long o[3];
    if (!triangle(N[0], N[1], N[2], o)) return {};
    k = {o[0], o[1], o[2]};
  } else if (n == 5) {
    long long s = 0;
    for (int v : N) s += v;
    if (s % 2 != 0) return {};
    for (int j = 0; j < 5; ++j) k[j] = s / 2 - N[(j + 2) % 5] - N[(j + 3) % 5];
  } else if (n == 6) {
    // Even sides: N_0 = k_5 + k_1, N_2 = k_1 + k_3, N_4 = k_3 + k_5: k_3 is opposite N_0 in that
    // triangle, k_5 opposite N_2, k_1 opposite N_4. Odd sides likewise with k_4, k_0, k_2.
    long long e[3], o[3];
    if (!triangle(N[0], N[2], N[4], e) || !triangle(N[1], N[3], N[5], o)) return {};
    k[3] = e[0];
    k[5] = e[1];
    k[1] = e[2];
    k[4] = o[0];
    k[0] = o[1];
    k[2] = o[2];
  } else {  // n == 4: N_0 = N_2 = k_1 + k_3, N_1 = N_3 = k_0 + k_2.
    if (N[0] != N[2] || N[1] != N[3]) return {};
    k[1] = (N[0] + 1) / 2;
    k[3] = N[0] / 2;
    k[0] = (N[1] + 1) / 2;
    k[2] = N[1] / 2;
  }
  std::vector<int> out(n);
  for (int j = 0; j < n; ++j) {
    if (k[j] < 1) return {};
    out[j] = static_cast<int>(k[j]);
  }
  return out;
}

IntervalSolution assign_intervals(const IntervalProblem& problem, const IntervalOptions& options) {
  const int nc = static_cast<int>(problem.target.size());
  const int cap = options.max_intervals;
  if (cap < 1) throw InvalidArgument("interval assignment: max_intervals must be >= 1");
  if (options.max_search_nodes < 1) throw InvalidArgument("interval assignment: max_search_nodes must be >= 1");
  if (!problem.min_intervals.empty() && static_cast<int>(problem.min_intervals.size()) != nc)
    throw InvalidArgument("interval assignment: min_intervals has the wrong size");
  if (!problem.fixed.empty() && static_cast<int>(problem.fixed.size()) != nc)
    throw InvalidArgument("interval assignment: fixed has the wrong size");
  for (int i = 0; i < nc; ++i) {
    const double t = problem.target[i];
    if (!(t > 0) || !std::isfinite(t))
      throw InvalidArgument("interval assignment: target of curve " + std::to_string(i) + " is not positive");
    const int lo = problem.min_intervals.empty() ? 1 : problem.min_intervals[i];
    if (lo < 1 || lo > cap)
      throw InvalidArgument("interval assignment: minimum of curve " + std::to_string(i) + " out of range");
    if (!problem.fixed.empty() && problem.fixed[i] != -1 && (problem.fixed[i] < lo || problem.fixed[i] > cap))
      throw InvalidArgument("interval assignment: fixed value of curve " + std::to_string(i) + " out of range");
  }
  const int nk = static_cast<int>(problem.kernels.size());
  for (int k = 0; k < nk; ++k) {
    const auto& ker = problem.kernels[k];
    const int ns = static_cast<int>(ker.sides.size());
    if (ker.scheme == KernelScheme::Mapped ? ns != 4 : (ns < 3 || ns > 6))
      throw InvalidArgument(kernel_name(k) + " has a side count its scheme does not allow");
    for (const auto& side : ker.sides) {
      if (side.empty()) throw InvalidArgument(kernel_name(k) + " has an empty side");
      for (int c : side)
        if (c < 0 || c >= nc) throw InvalidArgument(kernel_name(k) + " uses curve index " + std::to_string(c) + " out of range");
    }
  }

  // Union-find of single-curve opposite sides of mapped kernels; fixed values must agree.
  UnionFind uf(nc);
  std::vector<int> fixed_of(nc, -1), lo_of(nc, 1);
  for (int i = 0; i < nc; ++i) {
    fixed_of[i] = problem.fixed.empty() ? -1 : problem.fixed[i];
    lo_of[i] = problem.min_intervals.empty() ? 1 : problem.min_intervals[i];
  }
  for (int k = 0; k < nk; ++k) {
    const auto& ker = problem.kernels[k];
    if (ker.scheme != KernelScheme::Mapped) continue;
    for (int j = 0; j < 2; ++j) {
      if (ker.sides[j].size() != 1 || ker.sides[j + 2].size() != 1) continue;
      int a = uf.find(ker.sides[j][0]), b = uf.find(ker.sides[j + 2][0]);
      if (a == b) continue;
      if (fixed_of[a] >= 0 && fixed_of[b] >= 0 && fixed_of[a] != fixed_of[b])
        throw InputError(kernel_name(k) + " (mapped) has opposite sides fixed to " + std::to_string(fixed_of[a]) +
                         " and " + std::to_string(fixed_of[b]) + " intervals");
      uf.parent[b] = a;
      fixed_of[a] = std::max(fixed_of[a], fixed_of[b]);
      lo_of[a] = std::max(lo_of[a], lo_of[b]);
      if (fixed_of[a] >= 0 && fixed_of[a] < lo_of[a])
        throw InputError(kernel_name(k) + " (mapped) forces a fixed curve below the minimum of its opposite curve");
    }
  }
  std::vector<int> curve_class(nc), root_class(nc, -1);
  std::vector<ClassInfo> info;
  for (int i = 0; i < nc; ++i) {
    const int r = uf.find(i);
    if (root_class[r] < 0) {
      root_class[r] = static_cast<int>(info.size());
      info.push_back({{}, lo_of[r], fixed_of[r], options.objective});
    }
    curve_class[i] = root_class[r];
    info[curve_class[i]].targets.push_back(problem.target[i]);
  }
  const int ncls = static_cast<int>(info.size());

  // Rows.
  std::vector<Row> rows;
  std::vector<int> kvar_kernel;  // global k id -> kernel
  std::vector<int> kbase(nk, -1);
  for (int k = 0; k < nk; ++k) {
    const auto& ker = problem.kernels[k];
    const int ns = static_cast<int>(ker.sides.size());
    auto side_coef = [&](int j, int sign, std::map<int, int>& acc) {
      for (int c : ker.sides[j]) acc[curve_class[c]] += sign;
    };
    auto finish = [&](std::map<int, int>& acc, std::vector<int> kv) {
      Row row;
      row.kernel = k;
      for (auto [cls, co] : acc) {
        if (co == 0) continue;
        if (info[cls].fixed >= 0) row.rhs -= static_cast<long long>(co) * info[cls].fixed;
        else row.coef.push_back({cls, co});
      }
      row.kvars = std::move(kv);
      if (row.coef.empty() && row.kvars.empty()) {
        if (row.rhs != 0) throw InputError(kernel_name(k) + " has opposite sides with fixed unequal totals");
        return;
      }
      rows.push_back(std::move(row));
    };
    if (ker.scheme == KernelScheme::Mapped) {
      for (int j = 0; j < 2; ++j) {
        std::map<int, int> acc;
        side_coef(j, 1, acc);
        side_coef(j + 2, -1, acc);
        finish(acc, {});
      }
    } else {
      kbase[k] = static_cast<int>(kvar_kernel.size());
      for (int j = 0; j < ns; ++j) kvar_kernel.push_back(k);
      for (int j = 0; j < ns; ++j) {
        std::map<int, int> acc;
        side_coef(j, 1, acc);
        finish(acc, {kbase[k] + (j + ns - 1) % ns, kbase[k] + (j + 1) % ns});
      }
    }
  }

  // Components of the row graph (nodes: classes and k's).
  const int nkv = static_cast<int>(kvar_kernel.size());
  UnionFind cuf(ncls + nkv);
  for (const Row& row : rows) {
    int first = !row.coef.empty() ? row.coef[0].first : ncls + row.kvars[0];
    first = cuf.find(first);
    auto join = [&](int v) {
      const int r = cuf.find(v);
      if (r != first) cuf.parent[r] = first;
    };
    for (auto [cls, co] : row.coef) join(cls);
    for (int kv : row.kvars) join(ncls + kv);
  }
  // All k's of a midpoint kernel in one component (a hexagon's two triangles share none), so
  // that the component checks the whole kernel exactly.
  for (int kv = 1; kv < static_cast<int>(kvar_kernel.size()); ++kv)
    if (kvar_kernel[kv] == kvar_kernel[kv - 1]) {
      const int a = cuf.find(ncls + kv - 1), b = cuf.find(ncls + kv);
      if (a != b) cuf.parent[b] = a;
    }
  std::map<int, int> comp_of_root;
  std::vector<Component> comps;
  auto comp_index = [&](int v) {
    const int r = cuf.find(v);
    auto [it, fresh] = comp_of_root.try_emplace(r, static_cast<int>(comps.size()));
    if (fresh) comps.emplace_back();
    return it->second;
  };
  std::vector<char> in_rows(ncls, 0);
  for (int r = 0; r < static_cast<int>(rows.size()); ++r) {
    const Row& row = rows[r];
    const int ci = comp_index(!row.coef.empty() ? row.coef[0].first : ncls + row.kvars[0]);
    comps[ci].rows.push_back(r);
    if (comps[ci].kernels.empty() || comps[ci].kernels.back() != row.kernel) comps[ci].kernels.push_back(row.kernel);
    for (auto [cls, co] : row.coef) in_rows[cls] = 1;
  }
  for (int c = 0; c < ncls; ++c)
    if (in_rows[c]) comps[comp_index(c)].classes.push_back(c);
  for (int kv = 0; kv < nkv; ++kv) comps[comp_index(ncls + kv)].kvars.push_back(kv);
  for (auto& comp : comps) {
    std::sort(comp.kernels.begin(), comp.kernels.end());
    comp.kernels.erase(std::unique(comp.kernels.begin(), comp.kernels.end()), comp.kernels.end());
  }

  // Solve.
  std::vector<int> class_value(ncls, 0);
  for (int c = 0; c < ncls; ++c)
    if (!in_rows[c]) class_value[c] = best_free_value(info[c], cap);
  IntervalSolution sol;
  double bound_total = 0;
  for (const Component& comp : comps) {
    int budget = options.max_branch_nodes;
    ComponentSolver solver(comp, rows, info, problem, curve_class, cap, options.gomory_rounds);
    BnbResult res = solver.run(budget, sol.branch_nodes, options.max_search_nodes);
    if (!res.found) {
      std::string msg = kernel_name(comp.kernels.front()) + ": the interval conditions of this kernel";
      if (comp.kernels.size() > 1) msg += " and the " + std::to_string(comp.kernels.size() - 1) + " kernels it is linked to";
      if (res.gave_up)
        throw IntervalInfeasible(msg + " have no integer solution found within " + std::to_string(options.max_search_nodes) +
                                     " branch nodes", comp.kernels);
      throw IntervalInfeasible(msg + " have no integer solution", comp.kernels);
    }
    for (std::size_t i = 0; i < comp.classes.size(); ++i) class_value[comp.classes[i]] = res.value[i];
    sol.optimal = sol.optimal && res.optimal;
    bound_total += res.bound - res.cost;
  }

  // Result and exact check.
  sol.intervals.resize(nc);
  for (int i = 0; i < nc; ++i) sol.intervals[i] = class_value[curve_class[i]];
  sol.cost = 0;
  for (int i = 0; i < nc; ++i) {
    const int lo = problem.min_intervals.empty() ? 1 : problem.min_intervals[i];
    const int v = sol.intervals[i];
    if (v < lo || v > cap || (!problem.fixed.empty() && problem.fixed[i] >= 0 && problem.fixed[i] != v))
      throw InternalError("interval assignment: curve " + std::to_string(i) + " violates its bounds");
    sol.cost += deviation(options.objective, v, problem.target[i]);
  }
  sol.midpoint_k.resize(nk);
  for (int k = 0; k < nk; ++k) {
    if (!kernel_ok(problem.kernels[k], sol.intervals))
      throw InternalError(kernel_name(k) + " violates its conditions after solving");
    if (problem.kernels[k].scheme == KernelScheme::Midpoint) {
      std::vector<int> tot;
      for (const auto& side : problem.kernels[k].sides) {
        int s = 0;
        for (int c : side) s += sol.intervals[c];
        tot.push_back(s);
      }
      sol.midpoint_k[k] = midpoint_split(tot);
    }
  }
  sol.lower_bound = sol.cost + bound_total;
  return sol;
}

}  // namespace medmesh::meshing
