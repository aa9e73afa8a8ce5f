// Interval assignment: hand cases with known optima, midpoint_split checked exhaustively, random
// strip-and-junction decompositions checked against brute-force enumeration, a timing test on a
// large decomposition and the documented exceptions.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <map>
#include <random>
#include <vector>

#include "core/errors.hpp"
#include "meshing/interval_assignment.hpp"

using namespace medmesh::meshing;

namespace {

using Sides = std::vector<std::vector<int>>;

IntervalKernel mapped(Sides s) { return {KernelScheme::Mapped, std::move(s)}; }
IntervalKernel midpoint(Sides s) { return {KernelScheme::Midpoint, std::move(s)}; }

// Independent check of a solution: bounds, fixed values, every kernel's conditions (for midpoint
// kernels with the k_j returned), and the cost.
// `deviation` charges one curve (default: the relative |n - t| / t).
void expect_valid(const IntervalProblem& p, const IntervalSolution& s,
                  double (*deviation)(double, double) = [](double n, double t) { return std::abs(n - t) / t; }) {
  ASSERT_EQ(s.intervals.size(), p.target.size());
  double cost = 0;
  for (std::size_t i = 0; i < p.target.size(); ++i) {
    const int lo = p.min_intervals.empty() ? 1 : p.min_intervals[i];
    EXPECT_GE(s.intervals[i], lo);
    if (!p.fixed.empty() && p.fixed[i] >= 0) {
      EXPECT_EQ(s.intervals[i], p.fixed[i]);
    }
    cost += deviation(s.intervals[i], p.target[i]);
  }
  EXPECT_NEAR(s.cost, cost, 1e-9);
  ASSERT_EQ(s.midpoint_k.size(), p.kernels.size());
  for (std::size_t k = 0; k < p.kernels.size(); ++k) {
    std::vector<int> tot;
    for (const auto& side : p.kernels[k].sides) {
      int t = 0;
      for (int c : side) t += s.intervals[c];
      tot.push_back(t);
    }
    if (p.kernels[k].scheme == KernelScheme::Mapped) {
      EXPECT_EQ(tot[0], tot[2]) << "kernel " << k;
      EXPECT_EQ(tot[1], tot[3]) << "kernel " << k;
      EXPECT_TRUE(s.midpoint_k[k].empty());
    } else {
      const auto& kk = s.midpoint_k[k];
      const int n = static_cast<int>(tot.size());
      ASSERT_EQ(static_cast<int>(kk.size()), n) << "kernel " << k;
      for (int j = 0; j < n; ++j) {
        EXPECT_GE(kk[j], 1);
        EXPECT_EQ(tot[j], kk[(j + n - 1) % n] + kk[(j + 1) % n]) << "kernel " << k << " side " << j;
      }
    }
  }
}

bool feasible(const IntervalProblem& p, const std::vector<int>& n) {
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!p.fixed.empty() && p.fixed[i] >= 0 && n[i] != p.fixed[i]) return false;
    if (!p.min_intervals.empty() && n[i] < p.min_intervals[i]) return false;
  }
  for (const auto& ker : p.kernels) {
    std::vector<int> tot;
    for (const auto& side : ker.sides) {
      int t = 0;
      for (int c : side) t += n[c];
      tot.push_back(t);
    }
    if (ker.scheme == KernelScheme::Mapped) {
      if (tot[0] != tot[2] || tot[1] != tot[3]) return false;
    } else {
      // Independent of midpoint_split: search k_0, k_1 and propagate k_{j+1} = N_j - k_{j-1}.
      const int ns = static_cast<int>(tot.size());
      bool ok = false;
      const int kmax = *std::max_element(tot.begin(), tot.end());
      for (int k0 = 1; k0 < kmax && !ok; ++k0)
        for (int k1 = 1; k1 < kmax && !ok; ++k1) {
          std::vector<int> k(ns, 0);
          k[0] = k0;
          k[1] = k1;
          bool good = true;
          for (int j = 1; j + 1 < ns; ++j) k[j + 1] = tot[j] - k[j - 1];
          for (int j = 0; j < ns; ++j)
            if (k[j] < 1 || tot[j] != k[(j + ns - 1) % ns] + k[(j + 1) % ns]) good = false;
          ok = good;
        }
      if (!ok) return false;
    }
  }
  return true;
}

// Minimum cost over all assignments with values in [1, hi] (infinity if none is feasible).
double brute_force(const IntervalProblem& p, int hi) {
  const std::size_t nc = p.target.size();
  std::vector<int> n(nc, 1);
  double best = INFINITY;
  while (true) {
    if (feasible(p, n)) {
      double c = 0;
      for (std::size_t i = 0; i < nc; ++i) c += std::abs(n[i] - p.target[i]) / p.target[i];
      best = std::min(best, c);
    }
    std::size_t i = 0;
    while (i < nc && n[i] == hi) n[i++] = 1;
    if (i == nc) break;
    ++n[i];
  }
  return best;
}

// A random "strip and junction" decomposition: junctions are midpoint kernels (3..6 sides, or
// mapped quads); their sides ("ports") are joined in pairs by strips, chains of mapped kernels
// whose rungs carry the port curves through, with rails of one or two curves (two makes a
// multi-curve side). Unpaired ports end in a strip with a free end, or are boundary.
struct Generator {
  std::mt19937 rng;
  IntervalProblem p;
  double tmin, tmax;
  Generator(unsigned seed, double lo, double hi) : rng(seed), tmin(lo), tmax(hi) {}

  int curve() {
    p.target.push_back(std::uniform_real_distribution<double>(tmin, tmax)(rng));
    return static_cast<int>(p.target.size()) - 1;
  }
  std::vector<int> rail(double p_split) {
    if (std::bernoulli_distribution(p_split)(rng)) return {curve(), curve()};
    return {curve()};
  }
  void strip(std::vector<int> from, std::vector<int> to, int length, double p_split) {
    std::vector<int> rung = std::move(from);
    for (int i = 0; i < length; ++i) {
      std::vector<int> next = (i + 1 == length && !to.empty()) ? to : std::vector<int>{curve()};
      p.kernels.push_back(mapped({rung, rail(p_split), next, rail(p_split)}));
      rung = next;
    }
  }
  void build(int junctions, int max_length, double p_split, double p_dead_end) {
    std::vector<std::vector<int>> ports;
    for (int j = 0; j < junctions; ++j) {
      const int ns = std::uniform_int_distribution<int>(3, 6)(rng);
      Sides sides;
      for (int s = 0; s < ns; ++s) {
        sides.push_back(rail(p_split * 0.5));
        ports.push_back(sides.back());
      }
      const bool quad_mapped = ns == 4 && std::bernoulli_distribution(0.5)(rng);
      p.kernels.push_back(quad_mapped ? mapped(sides) : midpoint(sides));
    }
    std::shuffle(ports.begin(), ports.end(), rng);
    std::uniform_int_distribution<int> len(1, max_length);
    std::size_t i = 0;
    for (; i + 1 < ports.size(); i += 2) strip(ports[i], ports[i + 1], len(rng), p_split);
    for (; i < ports.size(); ++i)
      if (std::bernoulli_distribution(p_dead_end)(rng)) strip(ports[i], {}, len(rng), p_split);
  }
};

}  // namespace

TEST(IntervalAssignment, SingleMappedKernel) {
  IntervalProblem p;
  p.target = {3.2, 5, 2.8, 5};
  p.kernels = {mapped({{0}, {1}, {2}, {3}})};
  const auto s = assign_intervals(p);
  expect_valid(p, s);
  EXPECT_EQ(s.intervals, (std::vector<int>{3, 5, 3, 5}));
  EXPECT_NEAR(s.cost, 0.2 / 3.2 + 0.2 / 2.8, 1e-12);
  EXPECT_TRUE(s.optimal);
  EXPECT_NEAR(s.lower_bound, s.cost, 1e-9);
}

TEST(IntervalAssignment, TriangleNeedsEvenTotalAndTwoPerSide) {
  // N_j = k_{j-1} + k_{j+1} >= 2: every side needs two intervals (1,1,2 has k = 0).
  IntervalProblem p;
  p.target = {1, 1, 1};
  p.kernels = {midpoint({{0}, {1}, {2}})};
  const auto s = assign_intervals(p);
  expect_valid(p, s);
  EXPECT_EQ(s.intervals, (std::vector<int>{2, 2, 2}));
  EXPECT_NEAR(s.cost, 3.0, 1e-12);
  EXPECT_EQ(s.midpoint_k[0], (std::vector<int>{1, 1, 1}));
}

TEST(IntervalAssignment, TriangleOddTotal) {
  // 4 + 3 + 4 is odd: the cheapest fix moves a side with target 4 by one (cost 1/4).
  IntervalProblem p;
  p.target = {4, 3, 4};
  p.kernels = {midpoint({{0}, {1}, {2}})};
  const auto s = assign_intervals(p);
  expect_valid(p, s);
  EXPECT_NEAR(s.cost, 0.25, 1e-12);
  EXPECT_EQ(s.intervals[1], 3);
}

TEST(IntervalAssignment, Pentagon) {
  // Targets 2,2,2,2,3 (odd total): all 2 costs 1/3; raising the 3 gives k = 0, changing a 2
  // costs 1/2.
  IntervalProblem p;
  p.target = {2, 2, 2, 2, 3};
  p.kernels = {midpoint({{0}, {1}, {2}, {3}, {4}})};
  const auto s = assign_intervals(p);
  expect_valid(p, s);
  EXPECT_EQ(s.intervals, (std::vector<int>{2, 2, 2, 2, 2}));
  EXPECT_NEAR(s.cost, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(s.cost, brute_force(p, 6), 1e-12);
}

TEST(IntervalAssignment, Hexagon) {
  // Even sides (targets 1) form a triangle that needs 2 each; odd sides (2) are fine.
  IntervalProblem p;
  p.target = {1, 2, 1, 2, 1, 2};
  p.kernels = {midpoint({{0}, {1}, {2}, {3}, {4}, {5}})};
  const auto s = assign_intervals(p);
  expect_valid(p, s);
  EXPECT_EQ(s.intervals, (std::vector<int>{2, 2, 2, 2, 2, 2}));
  EXPECT_NEAR(s.cost, 3.0, 1e-12);
}

TEST(IntervalAssignment, MidpointQuadIsMappedWithTwoPerSide) {
  IntervalProblem p;
  p.target = {1, 3, 1.2, 3};
  p.kernels = {midpoint({{0}, {1}, {2}, {3}})};
  const auto s = assign_intervals(p);
  expect_valid(p, s);
  EXPECT_EQ(s.intervals, (std::vector<int>{2, 3, 2, 3}));
  EXPECT_NEAR(s.cost, 1.0 + 0.8 / 1.2, 1e-12);
}

TEST(IntervalAssignment, ChainOfMappedKernelsForcesEquality) {
  // A = [a b c d], B = [c e f g]: a = c = f. Targets 3, 4, 5: x = 4 costs 1/3 + 1/5.
  IntervalProblem p;
  p.target = {3, 2, 4, 2, 6, 5, 6};
  p.kernels = {mapped({{0}, {1}, {2}, {3}}), mapped({{2}, {4}, {5}, {6}})};
  const auto s = assign_intervals(p);
  expect_valid(p, s);
  EXPECT_EQ(s.intervals, (std::vector<int>{4, 2, 4, 2, 6, 4, 6}));
  EXPECT_NEAR(s.cost, 1.0 / 3 + 1.0 / 5, 1e-12);
}

TEST(IntervalAssignment, MultiCurveSideAndRepeatedCurve) {
  // [{a,b}, c, {d}, e]: a + b = d. Targets 2, 3, 4.5: d = 5 costs 1/9.
  IntervalProblem p;
  p.target = {2, 3, 3, 4.5, 3};
  p.kernels = {mapped({{0, 1}, {2}, {3}, {4}})};
  auto s = assign_intervals(p);
  expect_valid(p, s);
  EXPECT_EQ(s.intervals, (std::vector<int>{2, 3, 3, 5, 3}));
  EXPECT_NEAR(s.cost, 0.5 / 4.5, 1e-12);
  // The same curve on both sides cancels: [{a,b}, c, {a,d}, e] means b = d.
  IntervalProblem q;
  q.target = {2.4, 3, 1, 5, 1};
  q.kernels = {mapped({{0, 1}, {2}, {0, 3}, {4}})};
  s = assign_intervals(q);
  expect_valid(q, s);
  EXPECT_EQ(s.intervals[0], 2);
  EXPECT_EQ(s.intervals[1], 3);
  EXPECT_EQ(s.intervals[3], 3);
  EXPECT_NEAR(s.cost, 0.4 / 2.4 + 2.0 / 5, 1e-12);
}

TEST(IntervalAssignment, ConflictingTargets) {
  // a = c with targets 2 and 8: the cost has slope 1/2 - 1/8 > 0 on [2, 8], so x = 2.
  IntervalProblem p;
  p.target = {2, 5, 8, 5};
  p.kernels = {mapped({{0}, {1}, {2}, {3}})};
  const auto s = assign_intervals(p);
  expect_valid(p, s);
  EXPECT_EQ(s.intervals, (std::vector<int>{2, 5, 2, 5}));
  EXPECT_NEAR(s.cost, 0.75, 1e-12);
}

TEST(IntervalAssignment, FixedAndMinimum) {
  IntervalProblem p;
  p.target = {3, 5, 3, 5};
  p.fixed = {7, -1, -1, -1};
  p.min_intervals = {1, 6, 1, 1};
  p.kernels = {mapped({{0}, {1}, {2}, {3}})};
  const auto s = assign_intervals(p);
  expect_valid(p, s);
  EXPECT_EQ(s.intervals, (std::vector<int>{7, 6, 7, 6}));
  EXPECT_NEAR(s.cost, 4.0 / 3 + 0.2 + 4.0 / 3 + 0.2, 1e-12);
}

// A chain of three curves (targets 5, 2, 2) forced to sum to a fixed 30. The stretch is linear above
// the target, so it puts the whole excess on the curve with the largest target; the squared
// stretch shares it out (the minimum of sum (n_i / t_i - 1)^2 with sum n_i = 30 is near
// n_i = t_i + 0.636 t_i^2: 21, 4.5, 4.5), checked against brute force.
TEST(IntervalAssignment, SquaredStretchSharesAnImposedExcessOut) {
  IntervalProblem p;
  p.target = {5, 2, 2, 30, 1};
  p.fixed = {-1, -1, -1, 30, -1};
  p.kernels = {mapped({{0, 1, 2}, {4}, {3}, {4}})};
  IntervalOptions lin;
  lin.objective = IntervalObjective::Stretch;
  const auto a = assign_intervals(p, lin);
  auto stretch = [](double x, double t) { return x >= t ? x / t - 1 : t / x - 1; };
  auto squared = [](double x, double t) { const double r = x >= t ? x / t - 1 : t / x - 1; return r * r; };
  expect_valid(p, a, stretch);
  EXPECT_EQ(a.intervals[0] + a.intervals[1] + a.intervals[2], 30);
  EXPECT_EQ(a.intervals[0], 26);  // all of the excess on the first
  IntervalOptions sq;
  sq.objective = IntervalObjective::StretchSquared;
  const auto b = assign_intervals(p, sq);
  expect_valid(p, b, squared);
  // Brute force over n0 + n1 + n2 = 30.
  double best = 1e300;
  std::vector<int> arg;
  auto st = squared;
  for (int n0 = 1; n0 < 30; ++n0)
    for (int n1 = 1; n0 + n1 < 30; ++n1) {
      const int n2 = 30 - n0 - n1;
      const double c = st(n0, 5) + st(n1, 2) + st(n2, 2);
      if (c < best - 1e-12) best = c, arg = {n0, n1, n2};
    }
  // Optimal for its piecewise-linear model (breakpoints at factors of 1.5), so near the true optimum.
  EXPECT_LE(b.cost, best * 1.01);
  EXPECT_GT(b.intervals[1], 2);
  EXPECT_GT(b.intervals[2], 2);
  EXPECT_LT(b.intervals[0], 26);
}

TEST(IntervalAssignment, MidpointSplitExhaustive) {
  for (int n = 3; n <= 6; ++n) {
    const int hi = n == 6 ? 6 : 8;
    // All solutions by enumerating k in [1, hi - 1]^n (N_j >= k + 1, so k <= hi - 1 for N <= hi).
    std::map<std::vector<int>, std::vector<std::vector<int>>> sols;
    std::vector<int> k(n, 1);
    while (true) {
      std::vector<int> N(n);
      for (int j = 0; j < n; ++j) N[j] = k[(j + n - 1) % n] + k[(j + 1) % n];
      sols[N].push_back(k);
      int i = 0;
      while (i < n && k[i] == hi - 1) k[i++] = 1;
      if (i == n) break;
      ++k[i];
    }
    std::vector<int> N(n, 1);
    int with = 0;
    while (true) {
      const auto got = midpoint_split(N);
      auto it = sols.find(N);
      if (it == sols.end()) {
        EXPECT_TRUE(got.empty());
      } else {
        ++with;
        ASSERT_EQ(static_cast<int>(got.size()), n);
        for (int j = 0; j < n; ++j) {
          EXPECT_GE(got[j], 1);
          EXPECT_EQ(N[j], got[(j + n - 1) % n] + got[(j + 1) % n]);
        }
        if (n != 4) {
          EXPECT_EQ(it->second.size(), 1u);  // unique for 3, 5, 6
        }
        if (n == 4) {
          EXPECT_LE(std::abs(got[1] - got[3]), 1);
          EXPECT_LE(std::abs(got[0] - got[2]), 1);
        }
      }
      int i = 0;
      while (i < n && N[i] == hi) N[i++] = 1;
      if (i == n) break;
      ++N[i];
    }
    EXPECT_GT(with, 0);
  }
  EXPECT_THROW(midpoint_split({2, 2}), medmesh::InvalidArgument);
  EXPECT_THROW(midpoint_split({2, 2, 2, 2, 2, 2, 2}), medmesh::InvalidArgument);
}

TEST(IntervalAssignment, RandomSmallAgainstBruteForce) {
  int checked = 0;
  for (unsigned seed = 1; checked < 60 && seed < 2000; ++seed) {
    Generator g(seed, 0.6, 5.5);
    std::bernoulli_distribution coin(0.5);
    if (coin(g.rng)) {
      g.build(1, 1, 0.3, 0.5);
    } else {
      // Two mapped kernels side by side plus a triangle on one of their curves.
      const int a = g.curve(), b = g.curve(), c = g.curve(), d = g.curve(), e = g.curve(), f = g.curve();
      g.p.kernels.push_back(mapped({{a}, {b, c}, {d}, {e}}));
      g.p.kernels.push_back(midpoint({{d}, {f}, {b}}));
    }
    const int nc = static_cast<int>(g.p.target.size());
    if (nc > 7 || nc < 3) continue;
    if (seed % 5 == 0) {
      g.p.fixed.assign(nc, -1);
      g.p.fixed[seed % nc] = 1 + static_cast<int>(seed % 4);
    }
    const double brute = brute_force(g.p, 6);
    ++checked;
    if (std::isinf(brute)) {
      // No solution with values <= 6; the solver either proves none exists or finds a larger one.
      try {
        const auto s = assign_intervals(g.p);
        expect_valid(g.p, s);
        EXPECT_GT(*std::max_element(s.intervals.begin(), s.intervals.end()), 6) << "seed " << seed;
      } catch (const medmesh::InputError&) {
      }
      continue;
    }
    const auto s = assign_intervals(g.p);
    expect_valid(g.p, s);
    EXPECT_TRUE(s.optimal);
    IntervalOptions with_cuts;
    with_cuts.gomory_rounds = 5;
    const auto sc = assign_intervals(g.p, with_cuts);
    expect_valid(g.p, sc);
    EXPECT_NEAR(sc.cost, s.cost, 1e-9) << "seed " << seed;
    // The brute-force box contains a solution at least as good as the solver's only if the
    // solver's is in the box; the solver can never be worse than the box's best.
    EXPECT_LE(s.cost, brute + 1e-9) << "seed " << seed;
    if (*std::max_element(s.intervals.begin(), s.intervals.end()) <= 6) {
      EXPECT_NEAR(s.cost, brute, 1e-9) << "seed " << seed;
    }
  }
  EXPECT_GE(checked, 60);
}

TEST(IntervalAssignment, LargeDecompositionIsFast) {
  Generator g(12345, 1.0, 20.0);
  g.build(110, 4, 0.15, 0.6);
  IntervalProblem& p = g.p;
  const int nc = static_cast<int>(p.target.size());
  const int nk = static_cast<int>(p.kernels.size());
  EXPECT_GE(nc, 1800);
  EXPECT_GE(nk, 700);
  const auto t0 = std::chrono::steady_clock::now();
  const auto s = assign_intervals(p);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[ timing   ] %d curves, %d kernels: %.3f s, %d nodes, cost %.4f, optimal %d\n", nc, nk, secs,
              s.branch_nodes, s.cost, s.optimal ? 1 : 0);
  std::printf("[ timing   ] lower bound %.4f, proven gap %.3g %%\n", s.lower_bound,
              100 * (s.cost - s.lower_bound) / s.cost);
  expect_valid(p, s);
  EXPECT_LT(secs, 2.0);
  EXPECT_LE(s.lower_bound, s.cost + 1e-9);
  EXPECT_LT(s.cost - s.lower_bound, 1e-3 * s.cost);  // the documented gap
}

TEST(IntervalAssignment, MediumDecompositionsProvenOptimal) {
  // Optimality is proven by the complete search; with and without cuts the optimum must agree,
  // and the default budget must come within its proven bound of it.
  for (unsigned seed : {7u, 8u, 9u, 10u}) {
    Generator g(seed, 1.0, 12.0);
    g.build(20, 3, 0.2, 0.5);
    IntervalOptions full;
    full.max_branch_nodes = 1000000;
    const auto a = assign_intervals(g.p, full);
    expect_valid(g.p, a);
    EXPECT_TRUE(a.optimal);
    full.gomory_rounds = 10;
    const auto b = assign_intervals(g.p, full);
    expect_valid(g.p, b);
    EXPECT_TRUE(b.optimal);
    EXPECT_NEAR(a.cost, b.cost, 1e-9) << "seed " << seed;
    const auto c = assign_intervals(g.p);
    expect_valid(g.p, c);
    EXPECT_GE(c.cost, a.cost - 1e-9);
    EXPECT_LE(c.lower_bound, a.cost + 1e-9);
  }
}

TEST(IntervalAssignment, TinyBudgetStillFeasible) {
  // The budget ends the optimisation, never the search for a first solution.
  Generator g(4242, 1.0, 20.0);
  g.build(60, 4, 0.15, 0.6);
  g.p.fixed.assign(g.p.target.size(), -1);
  g.p.min_intervals.assign(g.p.target.size(), 1);
  for (std::size_t i = 0; i < g.p.target.size(); i += 37) g.p.min_intervals[i] = 3;
  for (std::size_t i = 5; i < g.p.target.size(); i += 101) g.p.fixed[i] = 2 * static_cast<int>(i % 5) + 4;
  for (int budget : {0, 1, 10}) {
    IntervalOptions o;
    o.max_branch_nodes = budget;
    try {
      const auto s = assign_intervals(g.p, o);
      expect_valid(g.p, s);
      EXPECT_LE(s.lower_bound, s.cost + 1e-9);
    } catch (const medmesh::InputError& e) {
      // Only acceptable if the complete search also finds nothing.
      IntervalOptions full;
      full.max_branch_nodes = 1000000;
      EXPECT_THROW(assign_intervals(g.p, full), medmesh::InputError) << e.what();
    }
  }
}

TEST(IntervalAssignment, InfeasibleThrowsInputError) {
  IntervalProblem p;
  p.target = {3, 5, 3, 5};
  p.fixed = {3, -1, 4, -1};
  p.kernels = {mapped({{0}, {1}, {2}, {3}})};
  EXPECT_THROW(assign_intervals(p), medmesh::InputError);
  // a + b = d with d fixed to 1: impossible since a, b >= 1.
  IntervalProblem q;
  q.target = {2, 3, 3, 4.5, 3};
  q.fixed = {-1, -1, -1, 1, -1};
  q.kernels = {mapped({{0, 1}, {2}, {3}, {4}})};
  EXPECT_THROW(assign_intervals(q), medmesh::InputError);
  // A triangle with fixed sides of odd total.
  IntervalProblem r;
  r.target = {3, 3, 3};
  r.fixed = {3, 3, 3};
  r.kernels = {midpoint({{0}, {1}, {2}})};
  EXPECT_THROW(assign_intervals(r), medmesh::InputError);
  // Through a chain: two fixed curves made equal by two kernels.
  IntervalProblem c;
  c.target = {2, 2, 2, 2, 2, 2, 2};
  c.fixed = {2, -1, -1, -1, -1, 3, -1};
  c.kernels = {mapped({{0}, {1}, {2}, {3}}), mapped({{2}, {4}, {5}, {6}})};
  EXPECT_THROW(assign_intervals(c), medmesh::InputError);
}

TEST(IntervalAssignment, SearchWithoutASolutionGivesUpAtItsNodeLimit) {
  // A triangle of targets 3, 3, 3: the relaxation's k's are half-integral (odd total), so the first
  // solution needs branching. With one node allowed the search gives up and says so; by default it
  // finds the solution.
  IntervalProblem r;
  r.target = {3, 3, 3};
  r.kernels = {midpoint({{0}, {1}, {2}})};
  IntervalOptions one;
  one.max_search_nodes = 1;
  try {
    assign_intervals(r, one);
    ADD_FAILURE() << "no IntervalInfeasible";
  } catch (const medmesh::IntervalInfeasible& e) {
    EXPECT_NE(std::string(e.what()).find("no integer solution found within 1 branch nodes"), std::string::npos) << e.what();
  }
  const IntervalSolution s = assign_intervals(r);
  expect_valid(r, s);
  one.max_search_nodes = 0;
  EXPECT_THROW(assign_intervals(r, one), medmesh::InvalidArgument);
}

TEST(IntervalAssignment, BadArgumentsThrowInvalidArgument) {
  IntervalProblem p;
  p.target = {3, 5, 3, 5};
  p.kernels = {mapped({{0}, {1}, {2}, {4}})};
  EXPECT_THROW(assign_intervals(p), medmesh::InvalidArgument);
  p.kernels = {mapped({{0}, {1}, {2}})};
  EXPECT_THROW(assign_intervals(p), medmesh::InvalidArgument);
  p.kernels = {mapped({{0}, {1}, {2}, {3}})};
  p.target[1] = 0;
  EXPECT_THROW(assign_intervals(p), medmesh::InvalidArgument);
}
