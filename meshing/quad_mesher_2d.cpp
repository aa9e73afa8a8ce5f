// All-quad meshing of kernels. See quad_mesher_2d.hpp.
#include "meshing/quad_mesher_2d.hpp"

#include <algorithm>
#include <map>
#include <array>
#include <chrono>
#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "meshing/interval_assignment.hpp"
#include "meshing/quality.hpp"

namespace medmesh::meshing {

using subdivide::CurveRole;
using subdivide::CurveUse;
using subdivide::Kernel;
using subdivide::KernelCurve;
using subdivide::Subdivision2D;

namespace {

using clock_type = std::chrono::steady_clock;
double seconds_since(clock_type::time_point t) { return std::chrono::duration<double>(clock_type::now() - t).count(); }

/// The fewest intervals of an arc turning by theta (radians): none spans more than 30 degrees.
int arc_min_intervals(double theta) { return std::max(1, static_cast<int>(std::ceil(theta / (30.0 * M_PI / 180.0)))); }

double quad_sj(const Mesh& m, const std::array<int, 4>& q) {
  std::array<Vec3, 4> p{m.nodes[q[0]], m.nodes[q[1]], m.nodes[q[2]], m.nodes[q[3]]};
  return quad_scaled_jacobian(std::span<const Vec3, 4>(p));
}

// The assignment row of a kernel: mapped with 4 sides, else midpoint; its sides' curves.
IntervalKernel interval_kernel(const Kernel& k) {
  IntervalKernel ik;
  ik.scheme = k.num_sides() == 4 ? KernelScheme::Mapped : KernelScheme::Midpoint;
  for (int j = 0; j < k.num_sides(); ++j) {
    std::vector<int> cs;
    for (const CurveUse& u : k.side(j)) cs.push_back(u.curve);
    ik.sides.push_back(std::move(cs));
  }
  return ik;
}

/// Builds the mesh: curve nodes, kernel interiors, quads.
class QuadBuilder {
 public:
  QuadBuilder(const Subdivision2D& sd, std::vector<Kernel> kernels, const QuadMeshOptions& opt)
      : sd_(sd), F_(*sd.face), opt_(opt), kernels_(std::move(kernels)) {}

  Mesh run(QuadMeshStats& st);
  /// The assignment problem over sd_'s curves and kernels_ (targets, minima, tips), no totals.
  IntervalProblem base_problem() const;

 private:
  /// base_problem's arc minima where the face's arcs turn both ways (see its definition);
  /// arc_len: the length of the face's curved boundary curves, A: the face's area.
  void relax_opposite_arcs(IntervalProblem& prob, double arc_len, double A) const;
  Subdivision2D sd_;  // a copy: respace_given_edges moves the ends of cuts along edges
  const Face& F_;
  QuadMeshOptions opt_;
  Mesh mesh_;
  std::vector<int> graph_node_;                 // subdivision node -> mesh node
  std::vector<std::vector<int>> curve_nodes_;   // per curve, mesh nodes from node0 to node1
  std::vector<std::vector<double>> curve_t_;    // per curve: its nodes' parameters if graded (else empty)
  std::vector<char> fixed_;                      // mesh node on the face boundary
  std::vector<std::array<int, 4>> quads_;
  std::vector<int> quad_kernel_;
  std::vector<Kernel> kernels_;                 // the kernels with their (possibly relaxed) corners

  bool add_corner(int kernel);
  void respace_given_edges(const std::vector<int>& intervals);

  double curve_target(const KernelCurve& c) const;
  void make_curve_nodes(const std::vector<int>& intervals);
  bool is_tip(int node) const;
  std::vector<int> use_nodes(const CurveUse& u) const;
  std::vector<int> side_nodes(const Kernel& k, int side) const;
  int add_node(Vec2 p, bool fixed) {
    fixed_.push_back(fixed ? 1 : 0);
    return mesh_.add_node(Vec3(p));
  }
  void tfi(const std::array<std::vector<int>, 4>& sides, int kernel);
  void midpoint(const Kernel& k, int kernel, const std::vector<int>& kj);
  void smooth(QuadMeshStats& st);
};

bool QuadBuilder::add_corner(int k) {
  // The non-corner node of a 4- or 5-sided kernel with the smallest interior angle becomes a corner.
  Kernel& K = kernels_[k];
  if (K.num_sides() >= 6) return false;
  const int n = static_cast<int>(K.boundary.size());
  int best = -1;
  double best_angle = 150.0;  // a flatter corner would give its quad an angle near 180
  for (int i = 0; i < n; ++i) {
    if (std::find(K.corners.begin(), K.corners.end(), i) != K.corners.end()) continue;
    auto in = sd_.use_polyline(K.boundary[(i + n - 1) % n], 2), out = sd_.use_polyline(K.boundary[i], 2);
    Vec2 d_out = normalized(out[1] - out[0]), d_back = normalized(in[in.size() - 2] - in.back());
    double a = std::atan2(cross(d_out, d_back), dot(d_out, d_back)) * 180.0 / M_PI;
    if (a <= 0) a += 360.0;
    if (a < best_angle) { best_angle = a; best = i; }
  }
  if (best < 0) return false;
  K.corners.push_back(best);
  std::sort(K.corners.begin(), K.corners.end());
  K.scheme = subdivide::KernelSchemeHint::Midpoint;
  return true;
}

// On an object edge whose total is given (QuadMeshOptions::edge_intervals) and which the
// subdivision splits into pieces, the ends of the cuts on it move to the nodes of a uniform
// spacing of the whole edge (the piece of n_i intervals ends at the fraction (n_1 + ... + n_i) / N
// of its parameter, which is proportional to length on lines, arcs and polylines). Every face meshing the
// edge with that total then puts its nodes at the same points, whatever its own cuts.
void QuadBuilder::respace_given_edges(const std::vector<int>& intervals) {
  curve_t_.assign(sd_.curves.size(), {});
  if (opt_.edge_intervals.empty()) return;
  std::map<int, std::vector<int>> pieces;  // object edge -> boundary curves on it
  for (std::size_t c = 0; c < sd_.curves.size(); ++c) {
    const KernelCurve& cu = sd_.curves[c];
    if (cu.role == CurveRole::Boundary && opt_.edge_intervals.count(cu.object_edge)) pieces[cu.object_edge].push_back(static_cast<int>(c));
  }
  for (auto& [edge, cs] : pieces) {
    const ObjectEdge& oe = F_.edges[sd_.curves[cs[0]].edge_index];
    // The node fractions along the edge in its own direction, if graded (and the count fits).
    std::vector<double> F;
    if (auto g = opt_.edge_gradings.find(edge); g != opt_.edge_gradings.end()) {
      int total = 0;
      for (int c : cs) total += intervals[c];
      const auto& f = g->second.fractions;
      if (static_cast<int>(f.size()) == total + 1) {
        if (g->second.start_vertex == F_.vertices[oe.v0].id) F = f;
        else if (g->second.start_vertex == F_.vertices[oe.v1].id)
          for (auto it = f.rbegin(); it != f.rend(); ++it) F.push_back(1.0 - *it);
      }
    }
    if (cs.size() < 2 && F.empty()) continue;
    std::sort(cs.begin(), cs.end(), [&](int a, int b) { return sd_.curves[a].t0 < sd_.curves[b].t0; });
    // Contiguous, increasing pieces only (a closed edge whose pieces wrap around keeps its cuts).
    bool chain = true;
    for (std::size_t i = 0; i < cs.size(); ++i) {
      const KernelCurve& cu = sd_.curves[cs[i]];
      chain &= cu.t1 > cu.t0;
      if (i > 0) chain &= sd_.curves[cs[i - 1]].node1 == cu.node0;
    }
    if (!chain) continue;
    const double T0 = sd_.curves[cs.front()].t0, T1 = sd_.curves[cs.back()].t1;
    int total = 0;
    for (int c : cs) total += intervals[c];
    if (!F.empty()) {
      // Each piece's nodes at the edge's fractions, as parameters of the piece.
      int at = 0;
      for (int c : cs) {
        std::vector<double>& t = curve_t_[c];
        const int n = intervals[c];
        const double a = F[at], b = F[at + n];
        for (int i = 0; i <= n; ++i) t.push_back(b > a ? (F[at + i] - a) / (b - a) : double(i) / n);
        at += n;
      }
    }
    int sum = 0;
    for (std::size_t i = 0; i + 1 < cs.size(); ++i) {
      sum += intervals[cs[i]];
      const double t = T0 + (T1 - T0) * (F.empty() ? double(sum) / total : F[sum]);
      KernelCurve &a = sd_.curves[cs[i]], &b = sd_.curves[cs[i + 1]];
      const int node = a.node1;
      const Vec2 p = oe.point_at(F_, t);
      a.t1 = b.t0 = t;
      sd_.nodes[node].p = p;
      for (KernelCurve& cut : sd_.curves) {
        if (cut.role != CurveRole::Cut || cut.polyline.empty()) continue;
        if (cut.node0 == node) cut.polyline.front() = p;
        if (cut.node1 == node) cut.polyline.back() = p;
        if (cut.node0 == node || cut.node1 == node) {
          cut.length = 0;
          for (std::size_t k = 0; k + 1 < cut.polyline.size(); ++k) cut.length += dist(cut.polyline[k], cut.polyline[k + 1]);
        }
      }
    }
    const double L = oe.length(F_);
    for (int c : cs) sd_.curves[c].length = L * (sd_.curves[c].t1 - sd_.curves[c].t0);
  }
}

double QuadBuilder::curve_target(const KernelCurve& c) const {
  if (!opt_.size_at) return std::max(c.length / opt_.size, 1e-6);
  // Boundary curves: 1 / h integrated along them. Cuts run across the part, one medial disc wide,
  // so they take the smallest size along them (the layers across the thickness there).
  const int n = 16;
  double t = 0, h_min = opt_.size;
  for (int i = 0; i < n; ++i) {
    Vec2 p = c.point_at(F_, (i + 0.5) / n);
    double h = std::min(opt_.size, std::max(opt_.size_at(p), 1e-3 * opt_.size));
    t += c.length / n / h;
    h_min = std::min(h_min, h);
  }
  if (c.role == CurveRole::Cut) t = std::max(t, c.length / h_min);
  return std::max(t, 1e-6);
}

bool QuadBuilder::is_tip(int node) const {
  const int ov = sd_.nodes[node].object_vertex;
  return ov >= 0 && F_.interior_angle(ov) < opt_.tip_angle * M_PI / 180.0;
}

// Grading towards a tip: interval i from the tip is min(h1 q^i, cap), q = 1.5.
constexpr double kTipGrowth = 1.5;
double graded_sum(int n, double h1, double cap) {
  double sum = 0, h = h1;
  for (int i = 0; i < n; ++i, h *= kTipGrowth) sum += std::min(h, cap);
  return sum;
}
/// First interval of a curve of length L and n intervals graded from one end, the rest capped
/// at 1.5 L / n; at least the uniform interval over 1.5^6 (about 11), so that many intervals do
/// not make the tip needlessly fine (the grading needs intervals proportional to the distance
/// from the tip, not smaller).
double tip_first_interval(int n, double L) {
  const double cap = 1.5 * L / n;
  double lo = 0, hi = cap;
  for (int it = 0; it < 80; ++it) (graded_sum(n, 0.5 * (lo + hi), cap) < L ? lo : hi) = 0.5 * (lo + hi);
  return std::max(0.5 * (lo + hi), L / n / std::pow(kTipGrowth, 6));
}
/// Parameters (0..1 by length) of n intervals graded from the start with first interval h1
/// (shared by every curve at the tip, so that nodes across the tip pair up), the cap adjusted.
std::vector<double> tip_parameters(int n, double L, double h1) {
  if (graded_sum(n, h1, L) < L) h1 = tip_first_interval(n, L);  // too fine for this curve alone
  if (n * h1 > L) h1 = L / n;                                   // too coarse: uniform
  double lo = 0, hi = L;
  for (int it = 0; it < 80; ++it) (graded_sum(n, h1, 0.5 * (lo + hi)) < L ? lo : hi) = 0.5 * (lo + hi);
  const double cap = 0.5 * (lo + hi);
  std::vector<double> t(n + 1, 0.0);
  double h = h1;
  for (int i = 0; i < n; ++i, h *= kTipGrowth) t[i + 1] = t[i] + std::min(h, cap);
  for (double& x : t) x /= t[n];
  return t;
}

void QuadBuilder::make_curve_nodes(const std::vector<int>& intervals) {
  graph_node_.assign(sd_.nodes.size(), -1);
  for (std::size_t i = 0; i < sd_.nodes.size(); ++i) {
    bool on_boundary = sd_.nodes[i].object_vertex >= 0 || sd_.nodes[i].object_edge >= 0;
    graph_node_[i] = add_node(sd_.nodes[i].p, on_boundary);
  }
  curve_nodes_.assign(sd_.curves.size(), {});
  // Boundary curves with one end at a tip, and per tip node the first interval its curves share.
  std::vector<int> tip_end(sd_.curves.size(), -1);
  std::map<int, double> tip_h1;
  for (std::size_t c = 0; c < sd_.curves.size(); ++c) {
    const KernelCurve& cu = sd_.curves[c];
    if (cu.role != CurveRole::Boundary || intervals[c] < 2) continue;
    const bool t0 = is_tip(cu.node0), t1 = is_tip(cu.node1);
    if (t0 == t1) continue;
    tip_end[c] = t0 ? cu.node0 : cu.node1;
    const double h1 = tip_first_interval(intervals[c], cu.length);
    auto [it, fresh] = tip_h1.emplace(tip_end[c], h1);
    if (!fresh) it->second = std::min(it->second, h1);
  }
  for (std::size_t c = 0; c < sd_.curves.size(); ++c) {
    const KernelCurve& cu = sd_.curves[c];
    const int n = intervals[c];
    auto& ids = curve_nodes_[c];
    ids.push_back(graph_node_[cu.node0]);
    // Uniform in arc length (exact on lines and arcs, where t is proportional to length), except
    // on a boundary curve running into a tip (QuadMeshOptions::tip_angle): there the spacing
    // grows geometrically from the tip, since where two tangent curves meet the width falls
    // faster than the distance and only intervals shrinking with that distance give valid quads.
    std::vector<double> t;
    if (c < curve_t_.size() && static_cast<int>(curve_t_[c].size()) == n + 1) {
      t = curve_t_[c];  // graded edge (QuadMeshOptions::edge_gradings)
    } else if (n > 1 && tip_end[c] >= 0) {
      t = tip_parameters(n, cu.length, tip_h1[tip_end[c]]);
      if (tip_end[c] == cu.node1) {  // graded from the end: mirror
        std::vector<double> m(t.size());
        for (std::size_t i = 0; i < t.size(); ++i) m[i] = 1.0 - t[t.size() - 1 - i];
        t = m;
      }
    }
    for (int i = 1; i < n; ++i)
      ids.push_back(add_node(cu.point_at(F_, t.empty() ? double(i) / n : t[i]), cu.role == CurveRole::Boundary));
    ids.push_back(graph_node_[cu.node1]);
    if (cu.role == CurveRole::Boundary) {
      for (int i = 0; i < n; ++i) {
        std::array<int, 2> e{ids[i], ids[i + 1]};
        mesh_.add_facet(CellType::Line2, e, cu.object_edge);
      }
    }
  }
}

std::vector<int> QuadBuilder::use_nodes(const CurveUse& u) const {
  std::vector<int> ids = curve_nodes_[u.curve];
  if (u.reversed) std::reverse(ids.begin(), ids.end());
  return ids;
}

std::vector<int> QuadBuilder::side_nodes(const Kernel& k, int side) const {
  std::vector<int> out;
  for (const CurveUse& u : k.side(side)) {
    auto ids = use_nodes(u);
    out.insert(out.end(), out.empty() ? ids.begin() : ids.begin() + 1, ids.end());
  }
  return out;
}

// Normalised cumulative chord length along a node list.
std::vector<double> params(const Mesh& m, const std::vector<int>& ids) {
  std::vector<double> s(ids.size(), 0.0);
  for (std::size_t i = 1; i < ids.size(); ++i) s[i] = s[i - 1] + norm(m.nodes[ids[i]] - m.nodes[ids[i - 1]]);
  double total = s.back();
  for (double& x : s) x = total > 0 ? x / total : 0.0;
  if (total <= 0)
    for (std::size_t i = 0; i < s.size(); ++i) s[i] = double(i) / std::max<std::size_t>(1, s.size() - 1);
  return s;
}

void QuadBuilder::tfi(const std::array<std::vector<int>, 4>& S, int kernel) {
  // Sides counter-clockwise, each from its first corner: S0 bottom (i), S1 right (j), S2 top
  // (reversed i), S3 left (reversed j).
  const int n = static_cast<int>(S[0].size()) - 1, m = static_cast<int>(S[1].size()) - 1;
  if (n < 1 || m < 1 || static_cast<int>(S[2].size()) - 1 != n || static_cast<int>(S[3].size()) - 1 != m)
    throw InternalError("quad mesher: kernel " + std::to_string(kernel) + ": opposite sides have different intervals");
  std::vector<int> B = S[0], R = S[1], T(S[2].rbegin(), S[2].rend()), L(S[3].rbegin(), S[3].rend());
  auto ub = params(mesh_, B), ut = params(mesh_, T), vl = params(mesh_, L), vr = params(mesh_, R);
  auto P = [&](int id) { return mesh_.nodes[id].xy(); };
  Vec2 p00 = P(B[0]), p10 = P(B[n]), p11 = P(T[n]), p01 = P(T[0]);
  std::vector<int> grid((n + 1) * (m + 1), -1);
  auto at = [&](int i, int j) -> int& { return grid[j * (n + 1) + i]; };
  for (int i = 0; i <= n; ++i) { at(i, 0) = B[i]; at(i, m) = T[i]; }
  for (int j = 0; j <= m; ++j) { at(0, j) = L[j]; at(n, j) = R[j]; }
  for (int j = 1; j < m; ++j)
    for (int i = 1; i < n; ++i) {
      double den = 1 - (ut[i] - ub[i]) * (vr[j] - vl[j]);
      double u = (ub[i] + (ut[i] - ub[i]) * vl[j]) / den;
      double v = vl[j] + (vr[j] - vl[j]) * u;
      Vec2 p = (1 - v) * P(B[i]) + v * P(T[i]) + (1 - u) * P(L[j]) + u * P(R[j]) -
               ((1 - u) * (1 - v) * p00 + u * (1 - v) * p10 + u * v * p11 + (1 - u) * v * p01);
      at(i, j) = add_node(p, false);
    }
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      quads_.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
      quad_kernel_.push_back(kernel);
    }
}

// Fractions tried by the "leading line" placement of the midpoint centre (variants 3 and up).
constexpr double kLeadBack[] = {0.03, 0.1, 0.2, 0.33};

void QuadBuilder::midpoint(const Kernel& k, int kernel, const std::vector<int>& kj) {
  // Tam & Armstrong's midpoint subdivision: side j is split after k_{j-1} intervals; lines of
  // k_j intervals join the split points to a centre; each corner's quad region is then mapped by
  // TFI. Two placements of the centre and the lines are tried and the better kept:
  //  - straight lines to the mean of the split points;
  //  - "midlines": line j follows the mean of the two sides it runs beside (side j+1 from its
  //    first corner and side j-1 back from corner j), with the end mismatches blended in, and the
  //    centre is where the longest lines lead. This follows a long curved tip (a cusp or a sharp
  //    corner cut off by a short side), where a straight line can leave the kernel.
  const int ns = k.num_sides();
  std::vector<std::vector<int>> sides(ns);
  std::vector<int> split(ns);
  for (int j = 0; j < ns; ++j) {
    sides[j] = side_nodes(k, j);
    int f = kj[(j + ns - 1) % ns];
    if (f < 1 || f >= static_cast<int>(sides[j].size()) - 1)
      throw InternalError("quad mesher: kernel " + std::to_string(kernel) + ": bad midpoint split");
    split[j] = f;
  }
  auto P = [&](int id) { return mesh_.nodes[id].xy(); };
  auto S = [&](int j) { return P(sides[j][split[j]]); };
  const std::size_t nodes0 = mesh_.nodes.size(), quads0 = quads_.size();
  const int lead = static_cast<int>(std::max_element(kj.begin(), kj.end()) - kj.begin());

  // variant 0: straight lines to the mean of the split points; 1: midlines to where the longest
  // lines lead; 2: midlines to the corners' parallelogram completions S_j + S_{j-1} - corner_j,
  // weighted by 1 / (intervals of the corner quad): a 1 x 1 quad at a cusp then fixes the centre.
  auto build = [&](int variant) {
    const bool midlines = variant > 0;
    Vec2 centre{0, 0};
    if (variant == 0) {
      for (int j = 0; j < ns; ++j) centre += S(j);
      centre = centre / ns;
    } else if (variant == 1) {
      double wsum = 0;
      for (int j = 0; j < ns; ++j) {
        double w = kj[j];
        centre += w * 0.5 * (S((j + 1) % ns) + S((j + ns - 1) % ns));
        wsum += w;
      }
      centre = centre / wsum;
    } else if (variant == 2) {
      double wsum = 0;
      for (int j = 0; j < ns; ++j) {
        const int jp = (j + ns - 1) % ns;
        double w = 1.0 / (double(kj[jp]) * kj[j]);
        centre += w * (S(j) + S(jp) - P(sides[j][0]));
        wsum += w;
      }
      centre = centre / wsum;
    } else {
      // The longest line leads: the centre just beyond the end of its midline, a fraction of the
      // way back to the midline's last node (so the corner quad before it is convex; at a cusp
      // only a small fraction keeps that quad's angles below 180 degrees).
      const int j = lead;
      const auto& A = sides[(j + 1) % ns];
      const auto& B = sides[(j + ns - 1) % ns];
      const int nb = static_cast<int>(B.size()) - 1, k = kj[j];
      const Vec2 end = 0.5 * (P(A[k]) + P(B[nb - k])), prev = 0.5 * (P(A[k - 1]) + P(B[nb - k + 1]));
      centre = end + (prev - end) * kLeadBack[variant - 3];
    }
    const int c = add_node(centre, false);
    std::vector<std::vector<int>> line(ns);  // line j from split point of side j to the centre
    for (int j = 0; j < ns; ++j) {
      const int jn = (j + 1) % ns, jp = (j + ns - 1) % ns;
      const int s0 = sides[j][split[j]];
      const Vec2 a = P(s0);
      // Sides beside line j: side j+1 from corner j+1 and side j-1 back from corner j.
      const auto& A = sides[jn];
      const auto& B = sides[jp];
      const int nb = static_cast<int>(B.size()) - 1;
      const Vec2 e0 = a - 0.5 * (P(A[0]) + P(B[nb])), e1 = centre - 0.5 * (P(A[kj[j]]) + P(B[nb - kj[j]]));
      line[j].push_back(s0);
      for (int i = 1; i < kj[j]; ++i) {
        double t = double(i) / kj[j];
        // (the leading line of variant 3 ends exactly at its midline: no blend towards the centre)
        const double te = variant >= 3 && j == lead ? 0.0 : t;
        Vec2 p = midlines ? 0.5 * (P(A[i]) + P(B[nb - i])) + (1 - t) * e0 + te * e1 : a + (centre - a) * t;
        line[j].push_back(add_node(p, false));
      }
      line[j].push_back(c);
    }
    for (int j = 0; j < ns; ++j) {
      int jp = (j + ns - 1) % ns;
      std::array<std::vector<int>, 4> q;
      q[0].assign(sides[j].begin(), sides[j].begin() + split[j] + 1);            // corner j -> split j
      q[1] = line[j];                                                             // split j -> centre
      q[2].assign(line[jp].rbegin(), line[jp].rend());                            // centre -> split j-1
      q[3].assign(sides[jp].begin() + split[jp], sides[jp].end());                // split j-1 -> corner j
      tfi(q, kernel);
    }
    double mn = INFINITY;
    for (std::size_t q = quads0; q < quads_.size(); ++q) mn = std::min(mn, quad_sj(mesh_, quads_[q]));
    return mn;
  };
  auto rollback = [&] {
    mesh_.nodes.resize(nodes0);
    fixed_.resize(nodes0);
    quads_.resize(quads0);
    quad_kernel_.resize(quads0);
  };
  double best = -INFINITY;
  int best_variant = 0;
  for (int v = 0; v < 3 + static_cast<int>(std::size(kLeadBack)); ++v) {
    if (v >= 3 && kj[lead] < 2) continue;
    double q = build(v);
    rollback();
    if (q > best + 1e-12) { best = q; best_variant = v; }
  }
  build(best_variant);
}

void QuadBuilder::smooth(QuadMeshStats& st) {
  const int nn = static_cast<int>(mesh_.nodes.size());
  std::vector<std::vector<int>> node_quads(nn), nbrs(nn);
  for (int q = 0; q < static_cast<int>(quads_.size()); ++q)
    for (int a = 0; a < 4; ++a) {
      int v = quads_[q][a];
      node_quads[v].push_back(q);
      for (int b : {quads_[q][(a + 1) % 4], quads_[q][(a + 3) % 4]})
        if (std::find(nbrs[v].begin(), nbrs[v].end(), b) == nbrs[v].end()) nbrs[v].push_back(b);
    }
  auto local_min = [&](int v) {
    double mn = INFINITY;
    for (int q : node_quads[v]) mn = std::min(mn, quad_sj(mesh_, quads_[q]));
    return mn;
  };
  auto try_move = [&](int v, Vec3 p, double before) {
    Vec3 old = mesh_.nodes[v];
    mesh_.nodes[v] = p;
    double after = local_min(v);
    // Never invert a valid neighbourhood; an inverted one may improve step by step (untangling).
    if (before > 0 ? (after > 0 && after >= before) : after > before) return after;
    mesh_.nodes[v] = old;
    return -1.0;
  };
  // Guarded Laplacian: a move is kept only if the worst element around the node does not get worse.
  for (int sweep = 0; sweep < opt_.smoothing_sweeps; ++sweep) {
    double moved = 0;
    for (int v = 0; v < nn; ++v) {
      if (fixed_[v] || nbrs[v].empty()) continue;
      Vec3 avg{0, 0, 0};
      for (int b : nbrs[v]) avg = avg + mesh_.nodes[b];
      avg = avg / static_cast<double>(nbrs[v].size());
      double before = local_min(v);
      Vec3 old = mesh_.nodes[v];
      for (double f : {1.0, 0.5, 0.25})
        if (try_move(v, old + (avg - old) * f, before) >= 0) {
          moved += norm(mesh_.nodes[v] - old);
          break;
        }
    }
    if (moved <= 1e-9 * opt_.size) break;
  }
  // Local optimisation of the worst elements: pattern search on the smallest scaled Jacobian around
  // the nodes of the quads within `optimise_band` of the worst one (and below optimise_below), so
  // the work follows the worst elements instead of the whole mesh.
  static const std::array<Vec3, 8> dirs = [] {
    std::array<Vec3, 8> d;
    for (int i = 0; i < 8; ++i) d[i] = Vec3(std::cos(i * 3.14159265358979323846 / 4), std::sin(i * 3.14159265358979323846 / 4), 0);
    return d;
  }();
  for (int sweep = 0; sweep < opt_.optimise_sweeps; ++sweep) {
    double worst = INFINITY;
    std::vector<double> qsj(quads_.size());
    for (std::size_t q = 0; q < quads_.size(); ++q) worst = std::min(worst, qsj[q] = quad_sj(mesh_, quads_[q]));
    const double limit = std::min(opt_.optimise_below, worst + opt_.optimise_band);
    bool improved = false;
    for (int v = 0; v < nn; ++v) {
      if (fixed_[v] || node_quads[v].empty()) continue;
      double before = INFINITY;
      for (int q : node_quads[v]) before = std::min(before, qsj[q]);
      if (before >= limit) continue;
      before = local_min(v);
      double h = 0;
      for (int b : nbrs[v]) h += norm(mesh_.nodes[b] - mesh_.nodes[v]);
      h /= nbrs[v].size();
      for (double step = 0.2 * h; step > 0.005 * h; step *= 0.5) {
        for (int moves = 0; moves < 8; ++moves) {
          bool found = false;
          Vec3 old = mesh_.nodes[v];
          for (const Vec3& d : dirs) {
            double r = try_move(v, old + d * step, before + 1e-9);
            if (r >= 0) {
              before = r;
              found = improved = true;
              break;
            }
          }
          if (!found) break;
        }
      }
    }
    if (!improved) break;
  }
  (void)st;
}

// Arcs turning left (sweep > 0: the face on the centre's side) lose the slivers between them and
// their chords; arcs turning right (holes, concave arcs) gain them. The face's area error is the
// losses less the gains, so it is at most the larger of the two sums, whatever counts the
// interval assignment then picks (more intervals only shrink either). Where a face has arcs
// turning both ways (an annulus, a rounded plate with round holes), each of the two groups may
// thus have the whole budget, shared by length within it, instead of sharing it with the other:
// the rule above, which adds them up, asked a tube's section of radii 5 and 6 for about 100
// intervals per circle; each group alone needs about 73 and 61. Faces whose arcs all turn one
// way keep that rule's counts; other curves (polylines) keep their share, taken from both groups.
void QuadBuilder::relax_opposite_arcs(IntervalProblem& prob, double arc_len, double A) const {
  if (!opt_.net_opposite_arcs) return;
  struct ArcCurve {
    std::size_t curve;
    bool loses;
    double theta, R, length;
    double err(int k) const { return 0.5 * R * R * (theta - k * std::sin(theta / k)); }
  };
  std::vector<ArcCurve> arcs;
  double others = 0, len_lose = 0, len_gain = 0;
  for (std::size_t i = 0; i < sd_.curves.size(); ++i) {
    const KernelCurve& c = sd_.curves[i];
    if (c.role != CurveRole::Boundary) continue;
    const ObjectEdge& e = F_.edges[c.edge_index];
    if (e.kind == CurveKind::Line) continue;
    if (e.kind != CurveKind::Arc) {
      others += opt_.arc_area_budget * A * c.length / arc_len;
      continue;
    }
    arcs.push_back({i, e.sweep > 0, std::abs(e.sweep * (c.t1 - c.t0)), e.radius, c.length});
    (e.sweep > 0 ? len_lose : len_gain) += c.length;
  }
  if (!(len_lose > 0) || !(len_gain > 0)) return;
  const double budget = opt_.arc_area_budget * A - others;
  for (const ArcCurve& a : arcs) {
    const double share = budget * a.length / (a.loses ? len_lose : len_gain);
    int n = arc_min_intervals(a.theta);
    while (n < prob.min_intervals[a.curve] && a.err(n) > share) ++n;
    prob.min_intervals[a.curve] = n;
    prob.target[a.curve] = std::max(curve_target(sd_.curves[a.curve]), static_cast<double>(n));
  }
}

IntervalProblem QuadBuilder::base_problem() const {
  IntervalProblem prob;
  prob.target.resize(sd_.curves.size());
  for (std::size_t c = 0; c < sd_.curves.size(); ++c) prob.target[c] = curve_target(sd_.curves[c]);
  // Arcs and other curves (B-splines, ellipses: polylines): enough intervals that the chords lose
  // at most arc_area_budget of the face's area in all (shared out by length), and no interval of
  // an arc spans more than 30 degrees.
  {
    auto curved = [&](const KernelCurve& c) {
      return c.role == CurveRole::Boundary && F_.edges[c.edge_index].kind != CurveKind::Line;
    };
    double arc_len = 0;
    for (const KernelCurve& c : sd_.curves)
      if (curved(c)) arc_len += c.length;
    const double A = std::abs(F_.area());
    prob.min_intervals.assign(sd_.curves.size(), 1);
    for (std::size_t i = 0; i < sd_.curves.size(); ++i) {
      const KernelCurve& c = sd_.curves[i];
      if (!curved(c)) continue;
      const ObjectEdge& e = F_.edges[c.edge_index];
      const double budget = opt_.arc_area_budget * A * c.length / arc_len;
      int n = 1;
      if (e.kind == CurveKind::Arc) {
        const double theta = std::abs(e.sweep * (c.t1 - c.t0)), R = e.radius;
        n = arc_min_intervals(theta);
        while (n < 100000 && 0.5 * R * R * (theta - n * std::sin(theta / n)) > budget) ++n;
      } else {
        // The area between the curve (finely sampled) and the chords of n intervals uniform in
        // length, as the nodes are placed below.
        constexpr int m = 256;
        std::vector<Vec2> fine(m + 1);
        for (int j = 0; j <= m; ++j) fine[j] = c.point_at(F_, static_cast<double>(j) / m);
        auto chord_area = [&](int n_) {
          double total = 0;
          for (int k = 0; k < n_; ++k) {
            const double u0 = static_cast<double>(k) / n_, u1 = static_cast<double>(k + 1) / n_;
            std::vector<Vec2> poly{c.point_at(F_, u0)};
            for (int j = static_cast<int>(std::floor(u0 * m)) + 1; j < m && static_cast<double>(j) / m < u1; ++j) poly.push_back(fine[j]);
            poly.push_back(c.point_at(F_, u1));
            double a = 0;
            for (std::size_t q = 0; q < poly.size(); ++q) {
              const Vec2& p0 = poly[q];
              const Vec2& p1 = poly[(q + 1) % poly.size()];
              a += p0.x * p1.y - p1.x * p0.y;
            }
            total += 0.5 * std::abs(a);
          }
          return total;
        };
        while (n < 2000 && chord_area(n) > budget) ++n;
      }
      prob.min_intervals[i] = n;
      prob.target[i] = std::max(prob.target[i], static_cast<double>(n));
    }
    relax_opposite_arcs(prob, arc_len, A);
  }
  // Tips (see QuadMeshOptions::tip_angle): the side opposite a sharp corner fixed to 2.
  std::vector<int> tip_fixed(sd_.curves.size(), -1);
  bool tips = false;
  for (const Kernel& k : kernels_) {
    if (k.num_sides() != 3) continue;
    for (int j = 0; j < 3; ++j) {
      const int node = sd_.use_start(k.boundary[k.corners[j]]);
      const int ov = sd_.nodes[node].object_vertex;
      if (ov < 0 || !(F_.interior_angle(ov) < opt_.tip_angle * M_PI / 180.0)) continue;
      auto opposite = k.side((j + 1) % 3);
      if (opposite.size() > 2) continue;
      for (const CurveUse& u : opposite) tip_fixed[u.curve] = opposite.size() == 1 ? 2 : 1;
      tips = true;
    }
  }
  if (tips) prob.fixed = tip_fixed;
  return prob;
}

Mesh QuadBuilder::run(QuadMeshStats& st) {
  mesh_.dimension = 2;
  auto t0 = clock_type::now();
  // Interval assignment over all curves. A kernel set with no integer solution (say a mapped
  // kernel whose side of two curves is forced equal to its opposite single curve) is relaxed:
  // a mapped kernel of that set takes its best remaining node as a fifth corner (midpoint
  // subdivision), and the assignment is solved again.
  IntervalProblem prob = base_problem();
  // Totals given per object edge (QuadMeshOptions::edge_intervals): one extra curve per such edge,
  // fixed to the total, tied to the edge's curves by a mapped "kernel" whose other two sides are
  // one free dummy curve (so N_0 = N_2 says the pieces sum to the total).
  const int n_curves = static_cast<int>(sd_.curves.size());
  std::vector<int> given_fixed(static_cast<std::size_t>(n_curves), -1);
  std::vector<IntervalKernel> ties;
  if (!opt_.edge_intervals.empty()) {
    std::map<int, std::vector<int>> pieces;
    for (int c = 0; c < n_curves; ++c)
      if (sd_.curves[c].role == CurveRole::Boundary && opt_.edge_intervals.count(sd_.curves[c].object_edge))
        pieces[sd_.curves[c].object_edge].push_back(c);
    if (!pieces.empty()) {
      // On a curve whose edge total is given, the chord budget (a fraction of this face's area) is
      // the caller's business (it took it into the total); only the 30-degree rule stays, so that
      // every face sharing the edge solves for it alike.
      for (const auto& [edge, cs] : pieces)
        for (int c : cs) {
          const KernelCurve& cu = sd_.curves[c];
          if (F_.edges[cu.edge_index].kind != CurveKind::Arc) continue;
          const double theta = std::abs(F_.edges[cu.edge_index].sweep * (cu.t1 - cu.t0));
          prob.min_intervals[c] = arc_min_intervals(theta);
          prob.target[c] = std::max(curve_target(cu), static_cast<double>(prob.min_intervals[c]));
        }
      const int dummy = static_cast<int>(prob.target.size());
      prob.target.push_back(1.0);
      prob.min_intervals.push_back(1);
      given_fixed.push_back(-1);
      for (const auto& [edge, cs] : pieces) {
        const int total = opt_.edge_intervals.at(edge);
        if (total < 1) throw InvalidArgument("mesh_quads: edge " + std::to_string(edge) + " is given fewer than one interval");
        const int extra = static_cast<int>(prob.target.size());
        prob.target.push_back(total);
        prob.min_intervals.push_back(1);
        given_fixed.push_back(total);
        IntervalKernel tie;
        tie.scheme = KernelScheme::Mapped;
        tie.sides = {cs, {dummy}, {extra}, {dummy}};
        ties.push_back(std::move(tie));
      }
    }
  }
  // The tips' fixed curves over the given totals; without tips (after they fail) the totals alone.
  auto with_given = [&](std::vector<int> f) {
    if (ties.empty()) return f;
    if (f.empty()) return given_fixed;
    f.resize(given_fixed.size(), -1);
    for (std::size_t i = static_cast<std::size_t>(n_curves); i < f.size(); ++i) f[i] = given_fixed[i];
    return f;
  };
  prob.fixed = with_given(prob.fixed);
  bool tips_fixed = false;
  for (int c = 0; c < n_curves && c < static_cast<int>(prob.fixed.size()); ++c) tips_fixed |= prob.fixed[c] >= 0;
  IntervalSolution sol;
  const std::vector<Kernel> original_kernels = kernels_;
  for (int attempt = 0;; ++attempt) {
    prob.kernels.clear();
    for (const Kernel& k : kernels_) prob.kernels.push_back(interval_kernel(k));
    prob.kernels.insert(prob.kernels.end(), ties.begin(), ties.end());
    try {
      IntervalOptions io;
      // With totals given from outside, the squared stretch shares an imposed excess out over the
      // pieces (their cut ends then move little when respaced).
      io.objective = ties.empty() ? IntervalObjective::Stretch : IntervalObjective::StretchSquared;
      sol = assign_intervals(prob, io);
      break;
    } catch (const IntervalInfeasible& e) {
      // The kernels named, then those linked to them through shared curves, nearest first.
      bool relaxed = false;
      std::vector<char> seen(kernels_.size(), 0);
      std::vector<int> queue;
      for (int k : e.kernels)  // the ties (numbered after the kernels) take no corner
        if (k >= 0 && k < static_cast<int>(kernels_.size()) && !seen[k]) seen[k] = 1, queue.push_back(k);
      for (std::size_t qi = 0; qi < queue.size() && !relaxed; ++qi) {
        int k = queue[qi];
        relaxed = add_corner(k);
        for (const CurveUse& u : kernels_[k].boundary)
          for (int nb : sd_.curves[u.curve].kernels)
            if (nb >= 0 && !seen[nb]) { seen[nb] = 1; queue.push_back(nb); }
      }
      if ((!relaxed || attempt > static_cast<int>(kernels_.size())) && tips_fixed) {
        // The tips cannot have 2 intervals even with extra corners: free them, undo the extra
        // corners, and start again.
        prob.fixed = with_given({});
        tips_fixed = false;
        kernels_ = original_kernels;
        st.relaxed_kernels = 0;
        attempt = 0;
        continue;
      }
      if (!relaxed || attempt > static_cast<int>(kernels_.size()))
        throw IntervalInfeasible(std::string("quad mesher: ") + e.what() + ", and no kernel of it can take another corner",
                                 e.kernels);
      ++st.relaxed_kernels;
    }
  }
  st.interval_cost = sol.cost;
  st.interval_optimal = sol.optimal;
  st.seconds_intervals = seconds_since(t0);

  auto t1 = clock_type::now();
  respace_given_edges(sol.intervals);
  make_curve_nodes(sol.intervals);
  for (int k = 0; k < static_cast<int>(kernels_.size()); ++k) {
    const Kernel& K = kernels_[k];
    if (K.num_sides() == 4) {
      std::array<std::vector<int>, 4> s{side_nodes(K, 0), side_nodes(K, 1), side_nodes(K, 2), side_nodes(K, 3)};
      tfi(s, k);
      ++st.kernels_mapped;
    } else {
      std::vector<int> kj = k < static_cast<int>(sol.midpoint_k.size()) ? sol.midpoint_k[k] : std::vector<int>{};
      if (kj.empty()) {
        std::vector<int> N;
        for (int j = 0; j < K.num_sides(); ++j) N.push_back(static_cast<int>(side_nodes(K, j).size()) - 1);
        kj = midpoint_split(N);
      }
      if (kj.empty()) throw InternalError("quad mesher: kernel " + std::to_string(k) + ": no midpoint split");
      midpoint(K, k, kj);
      ++st.kernels_midpoint;
    }
  }
  st.seconds_kernels = seconds_since(t1);
  auto t2 = clock_type::now();
  smooth(st);
  st.seconds_smoothing = seconds_since(t2);
  for (std::size_t q = 0; q < quads_.size(); ++q) mesh_.add_cell(CellType::Quad4, quads_[q], quad_kernel_[q]);
  for (std::size_t k = 0; k < kernels_.size(); ++k)
    mesh_.kernel_names.push_back("kernel_" + std::to_string(k) + (kernels_[k].num_sides() == 4 ? "_mapped" : "_midpoint"));
  return std::move(mesh_);
}

}  // namespace

Mesh mesh_quads(const Subdivision2D& sd, const QuadMeshOptions& options, QuadMeshStats* stats) {
  if (!(options.size > 0) || !std::isfinite(options.size))
    throw InvalidArgument("mesh_quads: the element size must be a positive number");
  QuadMeshStats own, &st = stats ? *stats : own;
  // Mesh with every kernel's best corners; where a kernel's worst quad is below retry_below, try
  // its next corner choice (the assignment and the mesh are redone) and keep the better mesh.
  std::vector<Kernel> kernels = sd.kernels;
  std::vector<std::size_t> next(kernels.size(), 0);
  Mesh best;
  double best_min = -INFINITY;
  for (int round = 0; round <= options.corner_retries; ++round) {
    QuadMeshStats s;
    Mesh m;
    try {
      m = QuadBuilder(sd, kernels, options).run(s);
    } catch (const IntervalInfeasible&) {
      if (round == 0) throw;
      break;  // an alternative made the intervals infeasible: keep the best mesh so far
    }
    std::vector<double> kmin(kernels.size(), INFINITY);
    for (std::size_t c = 0; c < m.num_cells(); ++c) {
      auto q = m.cell(c);
      kmin[m.cell_kernel[c]] = std::min(kmin[m.cell_kernel[c]], quad_sj(m, {q[0], q[1], q[2], q[3]}));
    }
    const double mn = *std::min_element(kmin.begin(), kmin.end());
    if (mn > best_min) {
      best_min = mn;
      best = std::move(m);
      st = s;
      st.corner_retries = round;
    }
    if (best_min >= options.retry_below) break;
    bool changed = false;
    for (std::size_t k = 0; k < kernels.size(); ++k)
      if (kmin[k] < options.retry_below && next[k] < sd.kernels[k].alternatives.size()) {
        kernels[k].corners = sd.kernels[k].alternatives[next[k]++];
        kernels[k].scheme = kernels[k].corners.size() == 4 ? subdivide::KernelSchemeHint::Mapped
                                                           : subdivide::KernelSchemeHint::Midpoint;
        changed = true;
      }
    if (!changed) break;
  }
  return best;
}

IntervalProblem quad_interval_problem(const Subdivision2D& sd, const QuadMeshOptions& options) {
  if (!(options.size > 0) || !std::isfinite(options.size))
    throw InvalidArgument("quad_interval_problem: the element size must be a positive number");
  IntervalProblem prob = QuadBuilder(sd, sd.kernels, options).base_problem();
  for (const Kernel& k : sd.kernels) prob.kernels.push_back(interval_kernel(k));
  return prob;
}

double estimate_quads(double area, double size) { return area / (size * size); }

}  // namespace medmesh::meshing
