// Medial-axis subdivision of a face into kernels. See medial_subdivision_2d.hpp for the method.
#include "subdivide/medial_subdivision_2d.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "core/errors.hpp"
#include "toolkit/toolkit.hpp"

namespace medmesh::subdivide {

namespace {

constexpr double kPi = 3.14159265358979323846;
/// With strips allowed (add_cut), a cut is refused next to another only where an end of one lies
/// within this fraction of the shorter length of an end of the other.
constexpr double kStripEnd = 0.02;

// ------------------------------------------------------------------ cut requests

/// Where a cut ends: an object vertex, a point inside an object edge, or a free node.
struct End {
  int vertex = -1;  // index into Face::vertices
  int edge = -1;    // index into Face::edges
  double t = 0;
  int free_node = -1;  // index into the free node list
  Vec2 p;
};

struct Cut {
  End a, b;
  std::vector<Vec2> via;  // interior polyline points
  std::string reason;
  Vec2 medial_point;      // where it crosses the medial axis (spokes go through it)
  bool has_medial_point = false;
  int chain = -1;         // the chain it crosses, and where
  double S = 0;
};

enum Priority { kTurning = 0, kConstriction = 1, kBranch = 2, kEnd = 3, kReflex = 4 };

/// A maximal path of primary medial edges through vertices of degree 2.
struct Chain {
  std::vector<std::pair<int, bool>> edges;  // (edge, forward)
  std::vector<double> start;                // arc length at the start of each edge
  double length = 0;
  bool closed = false;
  int v_begin = -1, v_end = -1;
};

struct Candidate {
  int chain = -1;
  double S = 0;
  int priority = 0;
  double r = 0;
  // Fixed chord (reflex and end cuts), else computed from the touching points at S.
  bool fixed = false;
  Vec2 pa, pb;
  std::string reason;
  int reflex_vertex = -1;  // for reflex cuts: the corner (index into Face::vertices)
};

class Subdivider {
 public:
  Subdivider(const MedialObject& mo, const MedialSubdivision2DOptions& opt, MedialSubdivision2DStats* stats)
      : mo_(mo), F_(*mo.face), opt_(opt), stats_(stats ? stats : &own_stats_) {
    diag_ = F_.diagonal();
    tol_ = 1e-9 * diag_;
  }

  Subdivision2D run();

 private:
  const MedialObject& mo_;
  const Face& F_;
  MedialSubdivision2DOptions opt_;
  MedialSubdivision2DStats* stats_;
  MedialSubdivision2DStats own_stats_;
  double diag_ = 1, tol_ = 1e-9;

  std::vector<Chain> chains_;
  std::vector<Cut> cuts_;
  std::vector<Vec2> free_nodes_;
  int free_at_build_ = 0;  // free nodes in the graph being analysed
  std::vector<std::vector<double>> chain_cut_S_;  // positions of cuts per chain (for repairs)
  std::vector<std::pair<int, double>> edge_chain_;  // medial edge -> (chain, S of its start end)
  std::vector<char> edge_fwd_;
  bool add_cut_in_largest_gap(int chain, const std::string& reason);

  // medial axis helpers
  int full_degree(int v) const { return static_cast<int>(mo_.vertices[v].edges.size()); }
  void build_chains();
  MedialSample chain_point(const Chain& c, double S, int* edge = nullptr, double* s_edge = nullptr) const;
  bool chord_at(int chain, double S, Vec2& pa, Vec2& pb) const;
  End attach(Vec2 p, double snap = 0) const;
  void collect_cuts();
  // strips_ok: a cut next to an existing one with no end near it (a strip between them, as under
  // the teeth of a saw) is no sliver; only cuts that nearly share an end and diverge little are.
  void add_cut(Vec2 pa, Vec2 pb, const std::string& reason, const Vec2* medial_point = nullptr, bool strips_ok = false);
  /// Cuts across medial edge e at radii sharp_ratio^k r_far from its end vf, towards a tip.
  void add_sharp_cuts(int e, int vf, double len, double r_far, double r_near);
  bool meets_boundary_well(const End& e, Vec2 toward) const;
  bool add_chain_cut(int chain, double S, const std::string& reason, bool strips_ok = false);
  void avoid_crossings();

  // graph
  Subdivision2D build_graph() const;
  std::vector<std::vector<CurveUse>> trace(const Subdivision2D& sd) const;
  Vec2 use_dir_start(const Subdivision2D& sd, const CurveUse& u) const;
  Vec2 use_dir_end(const Subdivision2D& sd, const CurveUse& u) const;
  double use_area_term(const Subdivision2D& sd, const CurveUse& u) const;

  // repairs
  bool repair_hole(const Subdivision2D& sd, const std::vector<CurveUse>& cycle);
  bool repair_repeated(const Subdivision2D& sd, const std::vector<CurveUse>& cycle);
  bool repair_reflex(const Subdivision2D& sd, int node, Vec2 dout, Vec2 dback);
  bool insert_core(const Subdivision2D& sd, const std::vector<CurveUse>& cycle, const std::vector<double>& angles);
  std::vector<double> node_angles(const Subdivision2D& sd, const std::vector<CurveUse>& cycle) const;
  std::vector<int> choose_corners(const std::vector<double>& angles_deg, const std::vector<double>& lengths,
                                  double max_angle, std::vector<std::vector<int>>* alternatives = nullptr) const;
};

// ------------------------------------------------------------------ chains

void Subdivider::build_chains() {
  const int ne = static_cast<int>(mo_.edges.size());
  std::vector<char> used(ne, 0);
  auto is_joint = [&](int v) {  // a vertex the chain passes through
    if (full_degree(v) != 2) return false;
    for (int e : mo_.vertices[v].edges)
      if (!mo_.edges[e].primary) return false;
    return true;
  };
  auto walk = [&](int v, int e0) {
    Chain c;
    c.v_begin = v;
    int e = e0, cur = v;
    while (true) {
      used[e] = 1;
      const MedialEdge& me = mo_.edges[e];
      bool fwd = me.v0 == cur;
      c.start.push_back(c.length);
      c.edges.push_back({e, fwd});
      c.length += toolkit::edge_length(mo_, e);
      int nxt = fwd ? me.v1 : me.v0;
      cur = nxt;
      if (!is_joint(cur)) break;
      int other = -1;
      for (int f : mo_.vertices[cur].edges)
        if (f != e) other = f;
      if (other < 0 || used[other]) {
        if (other >= 0 && cur == v) c.closed = true;
        break;
      }
      e = other;
    }
    c.v_end = cur;
    if (c.v_end == c.v_begin && is_joint(cur)) c.closed = true;
    chains_.push_back(std::move(c));
  };
  for (int v = 0; v < static_cast<int>(mo_.vertices.size()); ++v) {
    if (is_joint(v)) continue;
    for (int e : mo_.vertices[v].edges)
      if (mo_.edges[e].primary && !used[e]) walk(v, e);
  }
  for (int e = 0; e < ne; ++e)  // closed cycles of joints (an annulus)
    if (mo_.edges[e].primary && !used[e]) walk(mo_.edges[e].v0, e);
  chain_cut_S_.assign(chains_.size(), {});
  edge_chain_.assign(ne, {-1, 0.0});
  edge_fwd_.assign(ne, 1);
  for (int ci = 0; ci < static_cast<int>(chains_.size()); ++ci)
    for (std::size_t k = 0; k < chains_[ci].edges.size(); ++k) {
      auto [e, fwd] = chains_[ci].edges[k];
      edge_chain_[e] = {ci, chains_[ci].start[k]};
      edge_fwd_[e] = fwd;
    }
}

MedialSample Subdivider::chain_point(const Chain& c, double S, int* edge, double* s_edge) const {
  if (c.closed) {
    S = std::fmod(S, c.length);
    if (S < 0) S += c.length;
  }
  S = std::clamp(S, 0.0, c.length);
  std::size_t k = std::upper_bound(c.start.begin(), c.start.end(), S) - c.start.begin();
  k = k == 0 ? 0 : k - 1;
  auto [e, fwd] = c.edges[k];
  double len = toolkit::edge_length(mo_, e);
  double s = std::clamp(S - c.start[k], 0.0, len);
  if (!fwd) s = len - s;
  if (edge) *edge = e;
  if (s_edge) *s_edge = s;
  return toolkit::point_at_length(mo_, e, s);
}

bool Subdivider::chord_at(int chain, double S, Vec2& pa, Vec2& pb) const {
  int e = -1;
  double s = 0;
  MedialSample m = chain_point(chains_[chain], S, &e, &s);
  auto tp = toolkit::touching_points(mo_, {EntityKind::Edge, e}, m.p);
  if (tp.size() < 2) return false;
  pa = tp[0].point.xy();
  pb = tp[1].point.xy();
  for (std::size_t i = 2; i < tp.size(); ++i)  // keep the two farthest apart
    if (dist(tp[i].point.xy(), pa) > dist(pb, pa)) pb = tp[i].point.xy();
  return dist(pa, pb) > 1e-6 * diag_;
}

End Subdivider::attach(Vec2 p, double snap) const {
  End end;
  end.p = p;
  // Object vertices first, then edges: the closest boundary point decides.
  double best = INFINITY;
  for (int i = 0; i < static_cast<int>(F_.vertices.size()); ++i) {
    double d = dist(F_.vertices[i].p, p);
    if (d < best) { best = d; end.vertex = i; }
  }
  // A cut ending next to an object vertex would leave a tiny boundary piece (one squashed quad):
  // it ends at the vertex instead.
  if (best <= std::max(1e-7 * diag_, snap)) {
    end.p = F_.vertices[end.vertex].p;
    return end;
  }
  end.vertex = -1;
  best = INFINITY;
  for (int i = 0; i < static_cast<int>(F_.edges.size()); ++i) {
    ClosestPoint c = F_.edges[i].closest(F_, p);
    if (c.distance < best) { best = c.distance; end.edge = i; end.t = c.t; end.p = c.point; }
  }
  const ObjectEdge& e = F_.edges[end.edge];
  double len = e.length(F_);
  auto at_vertex = [&](int v) {
    End r;
    r.vertex = v;
    r.p = F_.vertices[v].p;
    return r;
  };
  if (end.t * len <= 1e-7 * diag_) return at_vertex(e.v0);
  if ((1 - end.t) * len <= 1e-7 * diag_) return at_vertex(e.v1);
  return end;
}

// ------------------------------------------------------------------ cuts

void Subdivider::add_cut(Vec2 pa, Vec2 pb, const std::string& reason, const Vec2* medial_point, bool strips_ok) {
  Cut c;
  const double snap = opt_.vertex_snap * dist(pa, pb);
  c.a = attach(pa, snap);
  c.b = attach(pb, snap);
  c.reason = reason;
  if (medial_point) { c.medial_point = *medial_point; c.has_medial_point = true; if (opt_.spokes) c.via = {*medial_point}; }
  if (dist(c.a.p, c.b.p) <= 1e-6 * diag_) return;
  if (c.a.vertex >= 0 && c.a.vertex == c.b.vertex) return;
  // A cut meeting the boundary at a grazing angle leaves a sliver between them: refuse it.
  if (!meets_boundary_well(c.a, c.b.p) || !meets_boundary_well(c.b, c.a.p)) return;
  // A cut running next to an existing one (both ends close) would leave a sliver between them.
  const double len = dist(c.a.p, c.b.p);
  for (const Cut& o : cuts_) {
    if (o.reason == "core") continue;
    double lo = std::min(len, dist(o.a.p, o.b.p));
    double d1 = dist(c.a.p, o.a.p) + dist(c.b.p, o.b.p), d2 = dist(c.a.p, o.b.p) + dist(c.b.p, o.a.p);
    if (strips_ok) {
      // The ends paired as the nearer pairing pairs them: both apart, a strip lies between.
      const double e1 = d1 <= d2 ? dist(c.a.p, o.a.p) : dist(c.a.p, o.b.p);
      const double e2 = d1 <= d2 ? dist(c.b.p, o.b.p) : dist(c.b.p, o.a.p);
      if (std::min(e1, e2) >= kStripEnd * lo) continue;
    }
    if (std::min(d1, d2) < opt_.sliver_ratio * lo) return;
  }
  cuts_.push_back(std::move(c));
}

bool Subdivider::meets_boundary_well(const End& e, Vec2 toward) const {
  const double min_angle = opt_.min_cut_angle * kPi / 180.0;
  Vec2 d = normalized(toward - e.p);
  auto angle_ccw = [](Vec2 from, Vec2 to) {
    double a = std::atan2(cross(from, to), dot(from, to));
    return a < 0 ? a + 2 * kPi : a;
  };
  if (e.edge >= 0) {
    Vec2 t = F_.edges[e.edge].tangent_at(F_, e.t);
    double a = angle_ccw(t, d);  // interior is on the left: a in (0, pi)
    return a >= min_angle && a <= kPi - min_angle;
  }
  if (e.vertex >= 0) {
    const Face& F = F_;
    int vid = F.vertices[e.vertex].id;
    auto inc = F.edges_at_vertex(vid);
    Vec2 tout, tin;
    for (int eid : inc) {
      const ObjectEdge& oe = F.edges[F.edge_index(eid)];
      if (oe.v0 == e.vertex) tout = oe.tangent_at(F, 0.0);
      if (oe.v1 == e.vertex) tin = oe.tangent_at(F, 1.0);
    }
    double sector = angle_ccw(tout, -tin);  // the interior angle
    double a = angle_ccw(tout, d);
    if (!opt_.reflex_normal_cuts && sector > kPi) {
      // One cut per reflex corner, bisecting it: refuse cuts that continue one of its edges.
      const double near = 20.0 * kPi / 180.0;
      if (std::abs(a - kPi) < near || std::abs(a - (sector - kPi)) < near) return false;
    }
    return a >= min_angle && a <= sector - min_angle;
  }
  return true;
}

bool Subdivider::add_chain_cut(int chain, double S, const std::string& reason, bool strips_ok) {
  Vec2 a, b;
  if (!chord_at(chain, S, a, b)) return false;
  Vec2 m = chain_point(chains_[chain], S).p.xy();
  std::size_t before = cuts_.size();
  add_cut(a, b, reason, &m, strips_ok);
  if (cuts_.size() == before) return false;
  cuts_.back().chain = chain;
  cuts_.back().S = S;
  chain_cut_S_[chain].push_back(S);
  return true;
}

void Subdivider::collect_cuts() {
  build_chains();
  const double leaf_r = 1e-6 * diag_;
  std::vector<char> reflex(F_.vertices.size(), 0);
  for (int i = 0; i < static_cast<int>(F_.vertices.size()); ++i)
    reflex[i] = F_.interior_angle(F_.vertices[i].id) > kPi + 1e-3;

  // Reflex cuts at the joints where the disc touches a reflex corner and one other place: the
  // corner's normals. A mildly reflex corner gets one cut instead, between its two normals.
  std::vector<std::vector<Candidate>> reflex_cand(chains_.size());
  for (int ci = 0; ci < static_cast<int>(chains_.size()) && opt_.reflex_normal_cuts; ++ci) {
    const Chain& c = chains_[ci];
    auto& cand = reflex_cand[ci];

    // Reflex cuts at the joints where the disc touches a reflex corner and one other place.
    for (std::size_t k = 0; k < c.edges.size(); ++k) {
      if (k == 0 && !c.closed) continue;
      auto [e, fwd] = c.edges[k];
      int v = fwd ? mo_.edges[e].v0 : mo_.edges[e].v1;
      const MedialVertex& mv = mo_.vertices[v];
      std::vector<Vec2> locs;
      for (const auto& t : mv.touching) {
        Vec2 q = t.point.xy();
        bool dup = false;
        for (Vec2 l : locs) dup = dup || dist(l, q) <= 1e-7 * diag_;
        if (!dup) locs.push_back(q);
      }
      if (locs.size() != 2) continue;
      int at_reflex = -1;
      for (int i = 0; i < 2; ++i)
        for (int vi = 0; vi < static_cast<int>(F_.vertices.size()); ++vi)
          if (reflex[vi] && dist(F_.vertices[vi].p, locs[i]) <= 1e-7 * diag_) at_reflex = i;
      if (at_reflex < 0) continue;
      int rv = -1;
      for (int vi = 0; vi < static_cast<int>(F_.vertices.size()); ++vi)
        if (reflex[vi] && dist(F_.vertices[vi].p, locs[at_reflex]) <= 1e-7 * diag_) rv = vi;
      Candidate cd;
      cd.reflex_vertex = rv;
      cd.chain = ci;
      cd.S = c.start[k];
      cd.priority = kReflex;
      cd.r = mv.radius;
      cd.fixed = true;
      cd.pa = locs[0];
      cd.pb = locs[1];
      cd.reason = "reflex";
      cand.push_back(cd);
    }
  }
  {
    std::map<int, std::vector<std::pair<int, int>>> by_vertex;  // corner -> (chain, index)
    for (int ci = 0; ci < static_cast<int>(chains_.size()); ++ci)
      for (int k = 0; k < static_cast<int>(reflex_cand[ci].size()); ++k)
        by_vertex[reflex_cand[ci][k].reflex_vertex].push_back({ci, k});
    std::vector<std::vector<char>> drop(chains_.size());
    for (int ci = 0; ci < static_cast<int>(chains_.size()); ++ci) drop[ci].assign(reflex_cand[ci].size(), 0);
    for (auto& [rv, list] : by_vertex) {
      if (list.size() != 2) continue;
      double angle = F_.interior_angle(F_.vertices[rv].id) * 180.0 / kPi;
      if (angle >= opt_.two_cut_reflex_angle) continue;
      auto [c0, k0] = list[0];
      auto [c1, k1] = list[1];
      if (c0 == c1) {  // one cut between the two normals
        Candidate& a = reflex_cand[c0][k0];
        a.S = 0.5 * (a.S + reflex_cand[c1][k1].S);
        a.fixed = false;
        drop[c1][k1] = 1;
      } else {  // keep the normal with the larger disc
        if (reflex_cand[c0][k0].r >= reflex_cand[c1][k1].r) drop[c1][k1] = 1;
        else drop[c0][k0] = 1;
      }
    }
    for (int ci = 0; ci < static_cast<int>(chains_.size()); ++ci) {
      std::vector<Candidate> kept;
      for (std::size_t k = 0; k < reflex_cand[ci].size(); ++k)
        if (!drop[ci][k]) kept.push_back(reflex_cand[ci][k]);
      reflex_cand[ci] = std::move(kept);
    }
  }

  for (int ci = 0; ci < static_cast<int>(chains_.size()); ++ci) {
    const Chain& c = chains_[ci];
    std::vector<Candidate> cand = reflex_cand[ci];
    auto radius_at_S = [&](double S) { return chain_point(c, S).r; };

    auto end_info = [&](bool begin, int& v, int& e) {
      v = begin ? c.v_begin : c.v_end;
      e = begin ? c.edges.front().first : c.edges.back().first;
    };
    if (!c.closed) {
      for (bool begin : {true, false}) {
        int v, e;
        end_info(begin, v, e);
        const MedialVertex& mv = mo_.vertices[v];
        if (full_degree(v) >= 3) {  // branch cut one radius along the chain
          // One radius along the chain; on a chain shorter than that towards another branch
          // vertex, its middle (so that two branch vertices never share one kernel).
          double off = opt_.branch_offset * mv.radius;
          int other = begin ? c.v_end : c.v_begin;
          if (off >= c.length && full_degree(other) >= 3) off = 0.5 * c.length;
          double S = begin ? off : c.length - off;
          bool suppressed = false;
          for (const auto& r : cand)
            if (r.priority == kReflex && (begin ? r.S < S : r.S > S)) suppressed = true;
          if (!suppressed && S > 0 && S < c.length) {
            Candidate cd;
            cd.chain = ci;
            cd.S = S;
            cd.priority = kBranch;
            cd.r = radius_at_S(S);
            cd.reason = "branch";
            cand.push_back(cd);
          }
        } else if (full_degree(v) == 1 && mv.radius > leaf_r) {  // the end of a slot
          Vec2 t = toolkit::tangent_at_vertex(mo_, e, v).xy();
          Vec2 n = perp(normalized(t)) * mv.radius;
          Vec2 a = mv.point.xy() + n, b = mv.point.xy() - n;
          if (F_.closest_boundary(a).distance <= 1e-7 * diag_ && F_.closest_boundary(b).distance <= 1e-7 * diag_) {
            Candidate cd;
            cd.chain = ci;
            cd.S = begin ? 0.0 : c.length;
            cd.priority = kEnd;
            cd.r = mv.radius;
            cd.fixed = true;
            cd.pa = a;
            cd.pb = b;
            cd.reason = "end";
            cand.push_back(cd);
          }
        }
      }
    }

    // Constrictions.
    for (std::size_t k = 0; k < c.edges.size(); ++k) {
      auto [e, fwd] = c.edges[k];
      double r_end = std::min(mo_.vertices[mo_.edges[e].v0].radius, mo_.vertices[mo_.edges[e].v1].radius);
      double len = toolkit::edge_length(mo_, e);
      for (const auto& x : toolkit::constrictions(mo_, e)) {
        if (!(x.radius < opt_.constriction_dip * r_end)) continue;
        Candidate cd;
        cd.chain = ci;
        cd.S = c.start[k] + (fwd ? x.s : len - x.s);
        cd.priority = kConstriction;
        cd.r = x.radius;
        cd.reason = "constriction";
        cand.push_back(cd);
      }
    }

    // ... and at joints of the chain where the radius is a local minimum (the minimum of two edges
    // meeting there, as between two holes made of two arcs each).
    const double r_chain_end = std::min(mo_.vertices[c.v_begin].radius, mo_.vertices[c.v_end].radius);
    for (std::size_t k = 1; k < c.edges.size(); ++k) {
      auto [e, fwd] = c.edges[k];
      int v = fwd ? mo_.edges[e].v0 : mo_.edges[e].v1;
      const double r = mo_.vertices[v].radius, eps = 1e-3 * (c.start[k] - c.start[k - 1]);
      const double eps2 = 1e-3 * toolkit::edge_length(mo_, e);
      if (!(r < opt_.constriction_dip * r_chain_end)) continue;
      if (!(radius_at_S(c.start[k] - eps) > r && radius_at_S(c.start[k] + eps2) > r)) continue;
      Candidate cd;
      cd.chain = ci;
      cd.S = c.start[k];
      cd.priority = kConstriction;
      cd.r = r;
      cd.reason = "constriction";
      cand.push_back(cd);
    }

    // Merge candidates closer than merge_distance radii.
    std::sort(cand.begin(), cand.end(), [](const Candidate& a, const Candidate& b) { return a.S < b.S; });
    std::vector<Candidate> kept;
    for (std::size_t i = 0; i < cand.size();) {
      std::size_t j = i + 1;
      while (j < cand.size() &&
             cand[j].S - cand[j - 1].S < opt_.merge_distance * std::max(tol_, std::min(cand[j].r, cand[j - 1].r)))
        ++j;
      int best = -1;
      for (std::size_t k = i; k < j; ++k) best = std::max(best, cand[k].priority);
      std::vector<Candidate> top;
      for (std::size_t k = i; k < j; ++k)
        if (cand[k].priority == best) top.push_back(cand[k]);
      if (top.size() == 1) {
        kept.push_back(top[0]);
      } else {
        Candidate m = top[0];
        double S = 0;
        for (const auto& t : top) S += t.S;
        m.S = S / top.size();
        m.fixed = false;  // a chord at the mean position
        kept.push_back(m);
      }
      i = j;
    }

    for (const auto& k : kept) {
      if (k.fixed) {
        Vec2 m = chain_point(c, k.S).p.xy();
        std::size_t before = cuts_.size();
        add_cut(k.pa, k.pb, k.reason, &m);
        if (cuts_.size() == before) continue;
        cuts_.back().chain = ci;
        cuts_.back().S = k.S;
        chain_cut_S_[ci].push_back(k.S);
      } else if (!add_chain_cut(ci, k.S, k.reason)) {
        continue;
      }
      if (k.reason == "reflex") ++stats_->reflex_cuts;
      else if (k.reason == "branch") ++stats_->branch_cuts;
      else if (k.reason == "end") ++stats_->end_cuts;
      else ++stats_->constriction_cuts;
    }

    // Turning cuts: no kernel spans more than max_turning of medial-axis direction change.
    std::vector<double> S_s, theta;  // cumulative turning along the chain
    {
      Vec2 prev_dir;
      bool have = false;
      double th = 0;
      for (std::size_t k = 0; k < c.edges.size(); ++k) {
        auto [e, fwd] = c.edges[k];
        double len = toolkit::edge_length(mo_, e);
        auto smp = toolkit::resample(mo_, e, std::max(len / 48, 1e-12));
        if (!fwd) std::reverse(smp.begin(), smp.end());
        double acc = 0;
        for (std::size_t i = 1; i < smp.size(); ++i) {
          Vec2 d = smp[i].p.xy() - smp[i - 1].p.xy();
          double l = norm(d);
          if (!(l > 0)) continue;
          d = d / l;
          if (have) th += std::abs(std::atan2(cross(prev_dir, d), dot(prev_dir, d)));
          prev_dir = d;
          have = true;
          acc += l;
          S_s.push_back(c.start[k] + acc);
          theta.push_back(th);
        }
      }
    }
    if (S_s.size() >= 2) {
      auto theta_at = [&](double S) {
        std::size_t i = std::lower_bound(S_s.begin(), S_s.end(), S) - S_s.begin();
        return theta[std::min(i, theta.size() - 1)];
      };
      auto S_at_theta = [&](double th) {
        std::size_t i = std::lower_bound(theta.begin(), theta.end(), th) - theta.begin();
        return S_s[std::min(i, S_s.size() - 1)];
      };
      std::vector<double> pos = chain_cut_S_[ci];
      std::sort(pos.begin(), pos.end());
      std::vector<std::pair<double, double>> gaps;  // [S0, S1] with turning to check
      if (c.closed) {
        if (pos.empty()) {
          double total = theta.back();
          int k = std::max(2, static_cast<int>(std::ceil(total / opt_.max_turning - 1e-9)));
          for (int i = 0; i < k; ++i) {
            if (add_chain_cut(ci, S_at_theta(total * i / k), "turning")) ++stats_->turning_cuts;
          }
        } else {
          for (std::size_t i = 0; i + 1 < pos.size(); ++i) gaps.push_back({pos[i], pos[i + 1]});
          gaps.push_back({pos.back(), pos.front() + c.length});
        }
      } else {
        double a = 0;
        for (double p : pos) { gaps.push_back({a, p}); a = p; }
        gaps.push_back({a, c.length});
      }
      for (auto [a, b] : gaps) {
        // turning over [a, b] (b may pass the closed chain's end)
        double turn = b <= c.length ? theta_at(b) - theta_at(a)
                                    : (theta.back() - theta_at(a)) + theta_at(b - c.length);
        if (!(turn > opt_.max_turning)) continue;
        int k = static_cast<int>(std::ceil(turn / opt_.max_turning - 1e-9));
        double th_a = theta_at(a);
        for (int i = 1; i < k; ++i) {
          double th = th_a + turn * i / k;
          double S = th <= theta.back() ? S_at_theta(th) : S_at_theta(th - theta.back());
          if (add_chain_cut(ci, S, "turning")) ++stats_->turning_cuts;
        }
      }
    }
  }

  // Sharp corners: cuts across the flap at radii shrinking geometrically towards the corner, so
  // the wedge becomes mapped strips and only a small tip is a 3-sided kernel.
  const double sharp = opt_.sharp_corner_angle * kPi / 180.0;
  for (int e = 0; e < static_cast<int>(mo_.edges.size()); ++e) {
    const MedialEdge& me = mo_.edges[e];
    // Flaps, and edges running into a cusp (two tangent curves, which may be marked primary).
    const int vc = mo_.vertices[me.v0].radius < mo_.vertices[me.v1].radius ? me.v0 : me.v1;
    const int vf = vc == me.v0 ? me.v1 : me.v0;
    const double len = toolkit::edge_length(mo_, e), r_far = mo_.vertices[vf].radius,
                 r_near = mo_.vertices[vc].radius;
    if (!(r_far > 0) || !(len > 0)) continue;
    if (r_near > 1e-6 * diag_) {
      // A blunt tip: a wedge narrower than the sharp angle that ends in a short edge (only flaps
      // beyond it), as two arcs or lines meeting at a small end face. Same cuts as a sharp corner.
      bool only_flaps = true;
      for (int oe : mo_.vertices[vc].edges)
        if (oe != e && mo_.edges[oe].primary) only_flaps = false;
      if (!only_flaps || !(r_near < opt_.sharp_tip * r_far) ||
          !((r_far - r_near) / len < std::sin(0.5 * sharp)))
        continue;
      add_sharp_cuts(e, vf, len, r_far, r_near);
      continue;
    }
    int corner = -1;
    for (const ObjectRef& d : me.defining)
      if (d.kind == EntityKind::Vertex) corner = F_.vertex_index(d.id);
    // The flap's corner end is where the radius is 0; its other end the vertex it comes from.
    if (corner < 0 && mo_.vertices[vc].radius <= 1e-6 * diag_) {  // a cusp: defined by its two curves
      for (int i = 0; i < static_cast<int>(F_.vertices.size()); ++i)
        if (dist(F_.vertices[i].p, mo_.vertices[vc].point.xy()) <= 1e-6 * diag_) corner = i;
    }
    if (corner < 0 || !(F_.interior_angle(F_.vertices[corner].id) < sharp)) continue;
    add_sharp_cuts(e, vf, len, r_far, 0.0);
  }
}

void Subdivider::add_sharp_cuts(int e, int vf, double len, double r_far, double r_near) {
  const MedialEdge& me = mo_.edges[e];
  auto s_from_far = [&](double s) { return vf == me.v0 ? s : len - s; };
  {
    for (double f = opt_.sharp_ratio; f >= opt_.sharp_tip && f * r_far > 1.5 * r_near; f *= opt_.sharp_ratio) {
      // Where the radius is f * r_far: bisection on the flap (the radius falls towards the corner).
      double lo = 0, hi = len;
      for (int it = 0; it < 60; ++it) {
        double mid = 0.5 * (lo + hi);
        if (toolkit::point_at_length(mo_, e, s_from_far(mid)).r > f * r_far) lo = mid;
        else hi = mid;
      }
      MedialSample m = toolkit::point_at_length(mo_, e, s_from_far(0.5 * (lo + hi)));
      auto tp = toolkit::touching_points(mo_, {EntityKind::Edge, e}, m.p);
      if (tp.size() < 2) continue;
      Vec2 mp = m.p.xy();
      std::size_t before = cuts_.size();
      add_cut(tp[0].point.xy(), tp[1].point.xy(), "sharp", &mp);
      if (cuts_.size() > before) ++stats_->sharp_cuts;
    }
  }
}

namespace {
bool segments_cross(Vec2 a, Vec2 b, Vec2 c, Vec2 d, double eps) {
  double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return ((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps)) && ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps));
}
std::vector<Vec2> cut_polyline(const Cut& c) {
  std::vector<Vec2> p{c.a.p};
  p.insert(p.end(), c.via.begin(), c.via.end());
  p.push_back(c.b.p);
  return p;
}
bool polylines_cross(const std::vector<Vec2>& p, const std::vector<Vec2>& q, double eps) {
  for (std::size_t i = 1; i < p.size(); ++i)
    for (std::size_t j = 1; j < q.size(); ++j)
      if (segments_cross(p[i - 1], p[i], q[j - 1], q[j], eps)) return true;
  return false;
}
}  // namespace

int cut_rank(const std::string& reason) {
  if (reason == "reflex") return 5;
  if (reason == "sharp") return 4;
  if (reason == "end") return 4;
  if (reason == "branch") return 3;
  if (reason == "constriction") return 2;
  if (reason == "turning") return 1;
  return 0;
}

void Subdivider::avoid_crossings() {
  // Straight chords of neighbouring discs can cross; the two spokes of a disc (from its centre to
  // the touching points) never cross another disc's spokes, so crossing chords become spokes.
  // Cuts that still cross (or repeat another) are dropped, the less important one first.
  const double eps = 1e-12 * diag_ * diag_;
  for (int round = 0; round < 3; ++round) {
    bool changed = false;
    for (std::size_t i = 0; i < cuts_.size(); ++i)
      for (std::size_t j = i + 1; j < cuts_.size(); ++j) {
        if (!polylines_cross(cut_polyline(cuts_[i]), cut_polyline(cuts_[j]), eps)) continue;
        for (std::size_t k : {i, j})
          if (cuts_[k].via.empty() && cuts_[k].has_medial_point) {
            cuts_[k].via = {cuts_[k].medial_point};
            changed = true;
          }
      }
    if (!changed) break;
  }
  auto same_end = [&](const End& a, const End& b) { return dist(a.p, b.p) <= 1e-7 * diag_; };
  std::vector<char> drop(cuts_.size(), 0);
  for (std::size_t i = 0; i < cuts_.size(); ++i)
    for (std::size_t j = i + 1; j < cuts_.size(); ++j) {
      if (drop[i] || drop[j]) continue;
      const Cut &a = cuts_[i], &b = cuts_[j];
      bool dup = (same_end(a.a, b.a) && same_end(a.b, b.b)) || (same_end(a.a, b.b) && same_end(a.b, b.a));
      if (dup || polylines_cross(cut_polyline(a), cut_polyline(b), eps))
        drop[cut_rank(a.reason) >= cut_rank(b.reason) ? j : i] = 1;
    }
  std::vector<Cut> kept;
  for (std::size_t i = 0; i < cuts_.size(); ++i)
    if (!drop[i]) kept.push_back(std::move(cuts_[i]));
  cuts_ = std::move(kept);
}

// ------------------------------------------------------------------ graph and regions

Subdivision2D Subdivider::build_graph() const {
  Subdivision2D sd;
  sd.face = mo_.face;
  const int nv = static_cast<int>(F_.vertices.size());
  for (int i = 0; i < nv; ++i) {
    KernelNode n;
    n.p = F_.vertices[i].p;
    n.object_vertex = F_.vertices[i].id;
    sd.nodes.push_back(n);
  }
  // Points inside object edges where cuts end.
  std::vector<std::vector<std::pair<double, int>>> splits(F_.edges.size());
  auto node_of = [&](const End& e) -> int {
    if (e.vertex >= 0) return e.vertex;
    if (e.free_node >= 0) return -1;  // filled below
    auto& sp = splits[e.edge];
    double len = F_.edges[e.edge].length(F_);
    for (auto& [t, id] : sp)
      if (std::abs(t - e.t) * len <= 1e-7 * diag_) return id;
    KernelNode n;
    n.p = e.p;
    n.object_edge = F_.edges[e.edge].id;
    sd.nodes.push_back(n);
    sp.push_back({e.t, static_cast<int>(sd.nodes.size()) - 1});
    return static_cast<int>(sd.nodes.size()) - 1;
  };
  std::vector<std::array<int, 2>> cut_nodes(cuts_.size());
  for (std::size_t i = 0; i < cuts_.size(); ++i) {
    cut_nodes[i][0] = node_of(cuts_[i].a);
    cut_nodes[i][1] = node_of(cuts_[i].b);
  }
  const int free_base = static_cast<int>(sd.nodes.size());
  for (Vec2 p : free_nodes_) {
    KernelNode n;
    n.p = p;
    sd.nodes.push_back(n);
  }
  for (std::size_t i = 0; i < cuts_.size(); ++i) {
    if (cuts_[i].a.free_node >= 0) cut_nodes[i][0] = free_base + cuts_[i].a.free_node;
    if (cuts_[i].b.free_node >= 0) cut_nodes[i][1] = free_base + cuts_[i].b.free_node;
  }
  // Boundary curves in loop order.
  for (const Loop& loop : F_.loops)
    for (int ei : loop.edges) {
      const ObjectEdge& e = F_.edges[ei];
      auto sp = splits[ei];
      sp.push_back({0.0, e.v0});
      sp.push_back({1.0, e.v1});
      std::sort(sp.begin(), sp.end());
      for (std::size_t k = 0; k + 1 < sp.size(); ++k) {
        KernelCurve c;
        c.role = CurveRole::Boundary;
        c.edge_index = ei;
        c.object_edge = e.id;
        c.t0 = sp[k].first;
        c.t1 = sp[k + 1].first;
        c.node0 = sp[k].second;
        c.node1 = sp[k + 1].second;
        c.length = e.length(F_) * (c.t1 - c.t0);
        if (e.kind == CurveKind::Polyline) {  // length fraction is not exact on polylines: measure
          double l = 0;
          Vec2 prev = c.point_at(F_, 0);
          for (int s = 1; s <= 32; ++s) {
            Vec2 q = c.point_at(F_, s / 32.0);
            l += dist(prev, q);
            prev = q;
          }
          c.length = l;
        }
        sd.curves.push_back(std::move(c));
      }
    }
  for (std::size_t i = 0; i < cuts_.size(); ++i) {
    KernelCurve c;
    c.role = CurveRole::Cut;
    c.node0 = cut_nodes[i][0];
    c.node1 = cut_nodes[i][1];
    c.polyline = cut_polyline(cuts_[i]);
    c.polyline.front() = sd.nodes[c.node0].p;
    c.polyline.back() = sd.nodes[c.node1].p;
    c.reason = cuts_[i].reason;
    for (std::size_t k = 1; k < c.polyline.size(); ++k) c.length += dist(c.polyline[k - 1], c.polyline[k]);
    sd.curves.push_back(std::move(c));
  }
  return sd;
}

Vec2 Subdivider::use_dir_start(const Subdivision2D& sd, const CurveUse& u) const {
  const KernelCurve& c = sd.curves[u.curve];
  if (c.role == CurveRole::Cut) {
    const auto& p = c.polyline;
    return u.reversed ? normalized(p[p.size() - 2] - p.back()) : normalized(p[1] - p[0]);
  }
  const ObjectEdge& e = F_.edges[c.edge_index];
  Vec2 t = e.tangent_at(F_, u.reversed ? c.t1 : c.t0);
  if (e.kind == CurveKind::Polyline) {  // already in the use's direction
    double f = u.reversed ? 1 - 1e-3 : 1e-3;
    return normalized(c.point_at(F_, f) - c.point_at(F_, u.reversed ? 1 : 0));
  }
  return normalized(u.reversed ? -t : t);
}

Vec2 Subdivider::use_dir_end(const Subdivision2D& sd, const CurveUse& u) const {
  CurveUse r{u.curve, !u.reversed};
  return -use_dir_start(sd, r);
}

double Subdivider::use_area_term(const Subdivision2D& sd, const CurveUse& u) const {
  // Twice the signed area contribution (x dy - y dx integrated along the use).
  const KernelCurve& c = sd.curves[u.curve];
  double a = 0;
  if (c.role == CurveRole::Boundary && F_.edges[c.edge_index].kind == CurveKind::Arc) {
    const ObjectEdge& e = F_.edges[c.edge_index];
    double th0 = e.angle0 + c.t0 * e.sweep, th1 = e.angle0 + c.t1 * e.sweep, R = e.radius;
    a = R * (e.center.x * (std::sin(th1) - std::sin(th0)) - e.center.y * (std::cos(th1) - std::cos(th0))) +
        R * R * (th1 - th0);
  } else {
    auto p = sd.use_polyline({u.curve, false});
    for (std::size_t i = 1; i < p.size(); ++i) a += cross(p[i - 1], p[i]);
  }
  return u.reversed ? -a : a;
}

std::vector<std::vector<CurveUse>> Subdivider::trace(const Subdivision2D& sd) const {
  const int nn = static_cast<int>(sd.nodes.size()), nc = static_cast<int>(sd.curves.size());
  // Half-edges: boundary curves forward only (interior on the left), cuts both ways.
  std::vector<std::vector<std::pair<double, CurveUse>>> out(nn);
  for (int c = 0; c < nc; ++c) {
    const KernelCurve& k = sd.curves[c];
    for (bool rev : {false, true}) {
      if (rev && k.role == CurveRole::Boundary) continue;
      CurveUse u{c, rev};
      Vec2 d = use_dir_start(sd, u);
      out[sd.use_start(u)].push_back({std::atan2(d.y, d.x), u});
    }
  }
  auto key = [](const CurveUse& u) { return 2 * u.curve + (u.reversed ? 1 : 0); };
  std::vector<char> used(2 * nc, 0);
  std::vector<std::vector<CurveUse>> cycles;
  for (int v = 0; v < nn; ++v)
    for (auto& [ang, u0] : out[v]) {
      if (used[key(u0)]) continue;
      std::vector<CurveUse> cyc;
      CurveUse u = u0;
      while (!used[key(u)]) {
        used[key(u)] = 1;
        cyc.push_back(u);
        int w = sd.use_end(u);
        Vec2 back = -use_dir_end(sd, u);
        double ab = std::atan2(back.y, back.x);
        double best = INFINITY;
        CurveUse nxt{-1, false};
        for (auto& [a, cand] : out[w]) {
          double cw = ab - a;
          while (cw <= 1e-12) cw += 2 * kPi;
          while (cw > 2 * kPi + 1e-12) cw -= 2 * kPi;
          if (cand.curve == u.curve && cand.reversed != u.reversed) cw = 2 * kPi + 1;  // going back: last resort
          if (cw < best) { best = cw; nxt = cand; }
        }
        if (nxt.curve < 0) throw InternalError("subdivision: dangling curve at node " + std::to_string(w));
        u = nxt;
        if (cyc.size() > static_cast<std::size_t>(2 * nc + 2))
          throw InternalError("subdivision: region tracing does not close");
      }
      if (!(u.curve == u0.curve && u.reversed == u0.reversed))
        throw InternalError("subdivision: the cuts do not form a planar graph near node " + std::to_string(v));
      cycles.push_back(std::move(cyc));
    }
  return cycles;
}

std::vector<double> Subdivider::node_angles(const Subdivision2D& sd, const std::vector<CurveUse>& cycle) const {
  // Interior angle (degrees) at the start node of each use, as the mesh will see it: along an arc,
  // towards the point 20 degrees of arc away (the mesher's chords span up to 30 degrees), since a
  // quad at a line-arc joint gets the chord's angle, not the tangent's.
  auto chord_dir = [&](const CurveUse& u, bool at_start) {
    const KernelCurve& c = sd.curves[u.curve];
    CurveUse w = at_start ? u : CurveUse{u.curve, !u.reversed};  // leaving the node
    if (c.role == CurveRole::Boundary && F_.edges[c.edge_index].kind == CurveKind::Arc) {
      const ObjectEdge& e = F_.edges[c.edge_index];
      double sweep = std::abs(e.sweep * (c.t1 - c.t0));
      double f = std::min(1.0, (20.0 * kPi / 180.0) / std::max(sweep, 1e-300));
      Vec2 from = sd.nodes[w.reversed ? c.node1 : c.node0].p;
      Vec2 to = c.point_at(F_, w.reversed ? 1 - f : f);
      return normalized(to - from);
    }
    return use_dir_start(sd, w);
  };
  std::vector<double> ang(cycle.size());
  for (std::size_t k = 0; k < cycle.size(); ++k) {
    const CurveUse& prev = cycle[(k + cycle.size() - 1) % cycle.size()];
    Vec2 dout = chord_dir(cycle[k], true);
    Vec2 dback = chord_dir(prev, false);
    double a = std::atan2(cross(dout, dback), dot(dout, dback));  // ccw from dout to dback
    if (a <= 0) a += 2 * kPi;
    ang[k] = a * 180.0 / kPi;
  }
  return ang;
}

namespace {
// Real-valued midpoint-subdivision line lengths k_j for side lengths L_j (N_j = k_{j-1} + k_{j+1}),
// or an empty vector when the system is singular in a way that has no solution.
std::vector<double> midpoint_lengths(const std::vector<double>& L) {
  const int n = static_cast<int>(L.size());
  std::vector<double> k(n, 0.0);
  if (n % 2 == 0) {  // two independent triangle-like systems (n = 4: k's only need L0 = L2 ...)
    if (n == 4) {
      double a = 0.5 * (L[0] + L[2]) / 2, b = 0.5 * (L[1] + L[3]) / 2;
      return {b, a, b, a};
    }
    for (int par = 0; par < 2; ++par) {  // sides of parity 1 - par determine k's of parity par
      int s0 = 1 - par, s1 = s0 + 2, s2 = (s0 + 4) % 6;
      // k_{s0-1}, k_{s0+1}, k_{s0+3}: N_s0 = k_{s0-1} + k_{s0+1}, N_s1 = k_{s0+1} + k_{s0+3}, N_s2 = k_{s0+3} + k_{s0-1}
      int a = (s0 + 5) % 6, b = (s0 + 1) % 6, c = (s0 + 3) % 6;
      k[b] = 0.5 * (L[s0] + L[s1] - L[s2]);
      k[c] = 0.5 * (L[s1] + L[s2] - L[s0]);
      k[a] = 0.5 * (L[s2] + L[s0] - L[s1]);
    }
    return k;
  }
  // Odd n: alternating sums, k_j = 1/2 * sum_i (-1)^i L_{j+1+2i} over i = 0..n-1.
  for (int j = 0; j < n; ++j) {
    double acc = 0;
    for (int i = 0; i < n; ++i) acc += (i % 2 ? -1.0 : 1.0) * L[(j + 1 + 2 * i) % n];
    k[j] = 0.5 * acc;
  }
  return k;
}
}  // namespace

std::vector<int> Subdivider::choose_corners(const std::vector<double>& angles, const std::vector<double>& lengths,
                                            double max_angle, std::vector<std::vector<int>>* alternatives) const {
  // Logical corners: the choice whose quads would have the best angles (see the costs below),
  // with side lengths that the scheme can follow (opposite sides alike for TFI, positive
  // centre lines for midpoint subdivision).
  const int m = static_cast<int>(angles.size());
  std::vector<int> cand;
  for (int i = 0; i < m; ++i)
    if (angles[i] < max_angle) cand.push_back(i);
  if (cand.size() < 3) return {};
  if (cand.size() > 14) {  // keep the sharpest
    std::sort(cand.begin(), cand.end(), [&](int a, int b) { return angles[a] < angles[b]; });
    cand.resize(14);
    std::sort(cand.begin(), cand.end());
  }
  // Cost of a choice, in scaled-Jacobian terms: a corner of angle a gives its quad an angle a
  // (cost 1 - sin a); a node left on a side is shared by two quads (cost 1 - sin(a / 2)).
  // Midpoint subdivision adds an irregular centre and is penalised slightly.
  const double deg = kPi / 180.0;
  auto corner_cost = [&](double a) { return 1.0 - std::sin(std::min(a, 179.0) * deg); };
  auto flat_cost = [&](double a) { return 1.0 - std::sin(0.5 * std::min(a, 359.0) * deg); };
  double flat_cost_all = 0;
  for (int i = 0; i < m; ++i) flat_cost_all += flat_cost(angles[i]);
  double best = INFINITY;
  std::vector<int> best_set;
  std::vector<std::pair<double, std::vector<int>>> ranked;  // the best few choices
  const int nc = static_cast<int>(cand.size());
  for (int n = 3; n <= std::min(6, nc); ++n) {
    double pen = n == 4 ? 0.0 : 0.1;
    std::vector<int> idx(n);
    std::iota(idx.begin(), idx.end(), 0);
    while (true) {
      double cost = flat_cost_all + pen;
      for (int i : idx) {
        double a = angles[cand[i]];
        cost += corner_cost(a) - flat_cost(a);
      }
      std::vector<double> L(n, 0.0);
      for (int j = 0; j < n; ++j)
        for (int u = cand[idx[j]]; u != cand[idx[(j + 1) % n]]; u = (u + 1) % m) L[j] += lengths[u];
      double P = 0;
      for (double x : L) P += x;
      if (n == 4) {
        auto ratio = [](double x, double y) { return std::max(x, y) / std::max(1e-300, std::min(x, y)); };
        cost += 0.15 * (std::log(ratio(L[0], L[2])) + std::log(ratio(L[1], L[3])));
      } else {
        auto k = midpoint_lengths(L);
        double kmin = *std::min_element(k.begin(), k.end());
        double rho = kmin / (P / (2.0 * n));  // 1 for a regular polygon
        if (rho < 0.35) cost += 3.0 * (0.35 - rho);
      }
      if (cost < best) {
        best = cost;
        best_set.clear();
        for (int i : idx) best_set.push_back(cand[i]);
      }
      if (alternatives && (ranked.size() < 4 || cost < ranked.back().first)) {
        std::vector<int> set;
        for (int i : idx) set.push_back(cand[i]);
        ranked.push_back({cost, std::move(set)});
        std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
        if (ranked.size() > 4) ranked.pop_back();
      }
      int p = n - 1;
      while (p >= 0 && idx[p] == nc - n + p) --p;
      if (p < 0) break;
      ++idx[p];
      for (int q = p + 1; q < n; ++q) idx[q] = idx[q - 1] + 1;
    }
  }
  if (alternatives) {
    alternatives->clear();
    for (std::size_t i = 1; i < ranked.size(); ++i) alternatives->push_back(ranked[i].second);
  }
  return best_set;
}

// ------------------------------------------------------------------ repairs

bool Subdivider::add_cut_in_largest_gap(int ci, const std::string& reason) {
  const Chain& c = chains_[ci];
  std::vector<double> pos = chain_cut_S_[ci];
  std::sort(pos.begin(), pos.end());
  double best_a = 0, best_len = -1;
  if (pos.empty()) {
    best_a = c.closed ? 0 : 0;
    best_len = c.length;
  } else if (c.closed) {
    for (std::size_t i = 0; i < pos.size(); ++i) {
      double a = pos[i], b = i + 1 < pos.size() ? pos[i + 1] : pos[0] + c.length;
      if (b - a > best_len) { best_len = b - a; best_a = a; }
    }
  } else {
    double a = 0;
    pos.push_back(c.length);
    for (double p : pos) {
      if (p - a > best_len) { best_len = p - a; best_a = a; }
      a = p;
    }
  }
  if (!(best_len > 1e-6 * diag_)) return false;
  return add_chain_cut(ci, best_a + 0.5 * best_len, reason);
}

bool Subdivider::repair_hole(const Subdivision2D& sd, const std::vector<CurveUse>& cycle) {
  // An untouched hole loop: cut across the longest chain next to it.
  int best_chain = -1;
  double best_len = -1;
  for (const CurveUse& u : cycle) {
    const KernelCurve& c = sd.curves[u.curve];
    if (c.role != CurveRole::Boundary) continue;
    for (const MedialRef& m : mo_.medial_of({EntityKind::Edge, c.object_edge})) {
      if (m.kind != EntityKind::Edge || !mo_.edges[m.id].primary) continue;
      int ci = edge_chain_[m.id].first;
      if (ci >= 0 && chains_[ci].length > best_len) { best_len = chains_[ci].length; best_chain = ci; }
    }
  }
  if (best_chain < 0) return false;
  bool ok = add_cut_in_largest_gap(best_chain, "hole");
  if (ok) ++stats_->repair_cuts;
  return ok;
}

bool Subdivider::repair_repeated(const Subdivision2D& sd, const std::vector<CurveUse>& cycle) {
  const int nb = static_cast<int>(sd.curves.size()) - static_cast<int>(cuts_.size());
  std::map<int, int> count;
  for (const CurveUse& u : cycle) ++count[u.curve];
  for (auto [c, n] : count) {
    if (n < 2 || c < nb) continue;
    int ci = cuts_[c - nb].chain;
    if (ci >= 0 && add_cut_in_largest_gap(ci, "hole")) {
      ++stats_->repair_cuts;
      return true;
    }
  }
  return false;
}

bool Subdivider::repair_reflex(const Subdivision2D& sd, int node, Vec2 dout, Vec2 dback) {
  // A reflex corner left inside a kernel: cut from it along the medial edge it defines whose
  // spoke best bisects the kernel's angle there.
  int ov = sd.nodes[node].object_vertex;
  if (ov < 0) return false;
  const Vec2 R = sd.nodes[node].p;
  const double sector = std::atan2(cross(dout, dback), dot(dout, dback)) + (cross(dout, dback) < 0 ? 2 * kPi : 0);
  double best_score = INFINITY;
  int best_chain = -1;
  double best_S = 0;
  for (const MedialRef& m : mo_.medial_of({EntityKind::Vertex, ov})) {
    if (m.kind != EntityKind::Edge || !mo_.edges[m.id].primary || edge_chain_[m.id].first < 0) continue;
    double len = toolkit::edge_length(mo_, m.id);
    if (!(len > 1e-6 * diag_)) continue;
    auto [ci, S0] = edge_chain_[m.id];
    for (double f : {0.5, 0.25, 0.75}) {
      double s = f * len;
      Vec2 P = toolkit::point_at_length(mo_, m.id, s).p.xy();
      Vec2 d = normalized(P - R);
      double a = std::atan2(cross(dout, d), dot(dout, d));
      if (a < 0) a += 2 * kPi;
      if (!(a > 0.15 * sector && a < 0.85 * sector)) continue;  // inside this kernel's angle
      double score = std::abs(a - 0.5 * sector);
      if (score < best_score) {
        best_score = score;
        best_chain = ci;
        best_S = S0 + (edge_fwd_[m.id] ? s : len - s);
      }
    }
  }
  if (best_chain < 0) return false;
  std::size_t before = cuts_.size();
  // A reflex corner left inside a kernel gives inverted quads whatever its mesh; a narrow strip
  // beside a neighbouring cut (the teeth of a saw over a deep block) meshes: no sliver refusal here.
  if (!add_chain_cut(best_chain, best_S, "reflex", true)) return false;
  // A repeat of an existing cut would loop: refuse it here.
  const Cut& c = cuts_.back();
  for (std::size_t i = 0; i < before; ++i) {
    const Cut& o = cuts_[i];
    auto same = [&](const End& x, const End& y) { return dist(x.p, y.p) <= 1e-7 * diag_; };
    if ((same(o.a, c.a) && same(o.b, c.b)) || (same(o.a, c.b) && same(o.b, c.a))) {
      cuts_.pop_back();
      chain_cut_S_[best_chain].pop_back();
      return false;
    }
  }
  ++stats_->repair_cuts;
  return true;
}

namespace {
Vec2 polygon_centroid(const std::vector<Vec2>& p) {
  double a = 0;
  Vec2 c;
  for (std::size_t i = 0; i < p.size(); ++i) {
    Vec2 q = p[i], r = p[(i + 1) % p.size()];
    double w = cross(q, r);
    a += w;
    c += (q + r) * w;
  }
  if (std::abs(a) < 1e-300) {
    for (Vec2 q : p) c += q;
    return c / static_cast<double>(p.size());
  }
  return c / (3 * a);
}
}  // namespace

bool Subdivider::insert_core(const Subdivision2D& sd, const std::vector<CurveUse>& cycle,
                             const std::vector<double>& angles) {
  // An O-grid: four split points on the region's boundary (its corners first), a quadrilateral
  // core inside, spokes from the split points to the core's corners along the inward bisectors.
  const int m = static_cast<int>(cycle.size());
  std::vector<double> P(m + 1, 0.0);
  for (int k = 0; k < m; ++k) P[k + 1] = P[k] + sd.curves[cycle[k].curve].length;
  const double total = P[m];
  struct Split { double pos; Vec2 p, inward; int node = -1; };
  std::vector<Split> splits;
  std::vector<int> order(m);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return angles[a] < angles[b]; });
  for (int k : order) {
    if (angles[k] >= 150 || splits.size() >= 4) break;
    Vec2 dout = use_dir_start(sd, cycle[k]);
    Vec2 dback = -use_dir_end(sd, cycle[(k + m - 1) % m]);
    splits.push_back({P[k], sd.nodes[sd.use_start(cycle[k])].p, normalized(dout + dback), sd.use_start(cycle[k])});
  }
  // Where a new split point at perimeter position `target` (within [lo, hi]) can go: the nearest
  // position on a boundary curve (cuts are shared with other kernels and are not split).
  auto place = [&](double target, double lo, double hi) -> bool {
    double best_d = INFINITY, best_pos = 0;
    int best_k = -1;
    for (int k = 0; k < m; ++k) {
      if (sd.curves[cycle[k].curve].role != CurveRole::Boundary) continue;
      for (double shift : {0.0, total, -total}) {
        double a = std::max(P[k] + shift, lo), b = std::min(P[k + 1] + shift, hi);
        if (a > b) continue;
        double x = std::clamp(target, a, b);
        if (std::abs(x - target) < best_d) { best_d = std::abs(x - target); best_pos = x - shift; best_k = k; }
      }
    }
    if (best_k < 0) return false;
    const CurveUse& u = cycle[best_k];
    const KernelCurve& c = sd.curves[u.curve];
    double f = c.length > 0 ? std::clamp((best_pos - P[best_k]) / c.length, 0.0, 1.0) : 0.0;
    double fc = u.reversed ? 1 - f : f;
    Vec2 p = c.point_at(F_, fc);
    Vec2 d = c.point_at(F_, std::min(1.0, fc + 1e-4)) - c.point_at(F_, std::max(0.0, fc - 1e-4));
    if (u.reversed) d = -d;
    splits.push_back({best_pos, p, perp(normalized(d)), -1});
    return true;
  };
  if (splits.empty()) {
    double s0 = 0;
    for (int k = 0; k < m; ++k)
      if (sd.curves[cycle[k].curve].role == CurveRole::Boundary) { s0 = P[k]; break; }
    for (int i = 0; i < 4; ++i)
      if (!place(s0 + total * i / 4, s0 + total * (i - 0.4) / 4, s0 + total * (i + 0.4) / 4)) return false;
  } else {
    // Spread the missing points over the gaps between the corners, largest share first.
    std::sort(splits.begin(), splits.end(), [](const Split& a, const Split& b) { return a.pos < b.pos; });
    struct Gap { double a, len; int count = 0; };
    std::vector<Gap> gaps;
    for (std::size_t i = 0; i < splits.size(); ++i) {
      double a = splits[i].pos, b = i + 1 < splits.size() ? splits[i + 1].pos : splits[0].pos + total;
      gaps.push_back({a, b - a});
    }
    auto has_boundary = [&](const Gap& g) {
      for (int k = 0; k < m; ++k)
        if (sd.curves[cycle[k].curve].role == CurveRole::Boundary)
          for (double shift : {0.0, total})
            if (P[k] + shift < g.a + g.len && P[k + 1] + shift > g.a) return true;
      return false;
    };
    for (std::size_t want = 4 - splits.size(); want > 0; --want) {
      Gap* best = nullptr;
      for (auto& g : gaps)
        if (has_boundary(g) && (!best || g.len / (g.count + 1) > best->len / (best->count + 1))) best = &g;
      if (!best) return false;
      ++best->count;
    }
    for (const auto& g : gaps)
      for (int i = 1; i <= g.count; ++i) {
        double step = g.len / (g.count + 1);
        if (!place(g.a + step * i, g.a + step * (i - 0.45), g.a + step * (i + 0.45))) return false;
      }
  }
  std::sort(splits.begin(), splits.end(), [](const Split& a, const Split& b) { return a.pos < b.pos; });

  auto poly = sd.boundary_polygon(cycle);
  Vec2 centre = polygon_centroid(poly);
  auto hits_boundary = [&](Vec2 a, Vec2 b) {
    const double eps = 1e-12 * diag_ * diag_;
    for (std::size_t i = 0; i < poly.size(); ++i)
      if (segments_cross(a, b, poly[i], poly[(i + 1) % poly.size()], eps)) return true;
    return false;
  };
  auto inside = [&](Vec2 q) {
    bool in = false;
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
      if ((poly[i].y > q.y) != (poly[j].y > q.y) &&
          q.x < poly[j].x + (q.y - poly[j].y) * (poly[i].x - poly[j].x) / (poly[i].y - poly[j].y))
        in = !in;
    }
    return in;
  };
  for (double scale : {0.5, 0.38, 0.28, 0.2}) {
    std::array<Vec2, 4> q;
    for (int i = 0; i < 4; ++i) q[i] = splits[i].p + splits[i].inward * (scale * dist(splits[i].p, centre));
    bool ok = true;
    double area = 0;
    for (int i = 0; i < 4; ++i) {
      area += cross(q[i], q[(i + 1) % 4]);
      if (!inside(q[i]) || hits_boundary(q[i], q[(i + 1) % 4])) ok = false;
      if (cross(q[(i + 1) % 4] - q[i], q[(i + 3) % 4] - q[i]) <= 0) ok = false;
      // spokes: from a point near the split point (the end itself touches the boundary)
      Vec2 a = splits[i].p + (q[i] - splits[i].p) * 0.02;  // past the sagitta of the sampled arcs
      if (hits_boundary(a, q[i])) ok = false;
      for (int j = 0; j < 4; ++j)
        if (segments_cross(splits[i].p, q[i], q[j], q[(j + 1) % 4], 1e-12 * diag_ * diag_)) ok = false;
    }
    if (!ok || area <= 0) continue;
    const int free_base = static_cast<int>(sd.nodes.size()) - free_at_build_;
    int f0 = static_cast<int>(free_nodes_.size());
    for (int i = 0; i < 4; ++i) free_nodes_.push_back(q[i]);
    for (int i = 0; i < 4; ++i) {
      Cut spoke;
      if (splits[i].node >= free_base) {
        spoke.a.free_node = splits[i].node - free_base;
        spoke.a.p = splits[i].p;
      } else {
        spoke.a = attach(splits[i].p);
      }
      spoke.b.free_node = f0 + i;
      spoke.b.p = q[i];
      spoke.reason = "core";
      cuts_.push_back(spoke);
      Cut side;
      side.a.free_node = f0 + i;
      side.a.p = q[i];
      side.b.free_node = f0 + (i + 1) % 4;
      side.b.p = q[(i + 1) % 4];
      side.reason = "core";
      cuts_.push_back(side);
    }
    ++stats_->cores;
    return true;
  }
  return false;
}

// ------------------------------------------------------------------ driver

std::vector<double> use_lengths(const Subdivision2D& sd, const std::vector<CurveUse>& cycle) {
  std::vector<double> l;
  for (const CurveUse& u : cycle) l.push_back(sd.curves[u.curve].length);
  return l;
}

Subdivision2D Subdivider::run() {
  collect_cuts();
  for (int round = 0; round <= opt_.max_repair_rounds; ++round) {
    avoid_crossings();
    Subdivision2D sd = build_graph();
    free_at_build_ = static_cast<int>(free_nodes_.size());
    auto cycles = trace(sd);
    std::vector<double> areas;
    for (const auto& cyc : cycles) {
      double a = 0;
      for (const auto& u : cyc) a += use_area_term(sd, u);
      areas.push_back(0.5 * a);
    }
    bool changed = false;
    for (std::size_t i = 0; i < cycles.size(); ++i) {
      if (areas[i] < 0) {
        changed |= repair_hole(sd, cycles[i]);
        continue;
      }
      std::map<int, int> count;
      bool repeated = false;
      for (const auto& u : cycles[i]) repeated |= ++count[u.curve] > 1;
      if (repeated) changed |= repair_repeated(sd, cycles[i]);
    }
    if (changed) continue;
    std::vector<std::vector<double>> angles(cycles.size());
    for (std::size_t i = 0; i < cycles.size(); ++i) {
      angles[i] = node_angles(sd, cycles[i]);
      for (std::size_t k = 0; k < cycles[i].size(); ++k)
        if (angles[i][k] > opt_.max_reflex_angle) {
          const CurveUse& u = cycles[i][k];
          const CurveUse& prev = cycles[i][(k + cycles[i].size() - 1) % cycles[i].size()];
          changed |= repair_reflex(sd, sd.use_start(u), use_dir_start(sd, u), -use_dir_end(sd, prev));
        }
    }
    if (changed) continue;
    std::vector<std::vector<int>> corners(cycles.size());
    std::vector<std::vector<std::vector<int>>> alternatives(cycles.size());
    for (std::size_t i = 0; i < cycles.size(); ++i) {
      corners[i] = choose_corners(angles[i], use_lengths(sd, cycles[i]), opt_.max_corner_angle, &alternatives[i]);
      if (!corners[i].empty()) {
        // Fewer than three good corners (a cap between a cut and a bulging boundary): a flat
        // logical corner would give its quad nearly 180 degrees, an O-grid core does better.
        int good = 0;
        double flattest = 0;
        for (double a : angles[i]) good += a < opt_.good_corner_angle;
        for (int c : corners[i]) flattest = std::max(flattest, angles[i][c]);
        if (good < 3 && flattest >= opt_.good_corner_angle && insert_core(sd, cycles[i], angles[i])) {
          changed = true;
          continue;
        }
      }
      if (corners[i].empty()) {
        if (insert_core(sd, cycles[i], angles[i])) {
          changed = true;
          continue;
        }
        // No core fits (a thin sliver): use its sharpest nodes as corners.
        corners[i] = choose_corners(angles[i], use_lengths(sd, cycles[i]), 360.0);
        if (corners[i].empty())
          throw InternalError("subdivision of " + F_.source + ": region " + std::to_string(i) +
                              " has fewer than 3 nodes and no core fits inside it");
      }
    }
    if (changed) continue;
    for (std::size_t i = 0; i < cycles.size(); ++i) {
      if (areas[i] < 0) throw InternalError("subdivision of " + F_.source + ": a hole is not connected by cuts");
      Kernel k;
      k.boundary = cycles[i];
      k.corners = corners[i];
      k.alternatives = alternatives[i];
      k.scheme = k.corners.size() == 4 ? KernelSchemeHint::Mapped : KernelSchemeHint::Midpoint;
      k.area = areas[i];
      k.centre = polygon_centroid(sd.boundary_polygon(cycles[i]));
      const int id = static_cast<int>(sd.kernels.size());
      for (const CurveUse& u : k.boundary) sd.curves[u.curve].kernels[u.reversed ? 1 : 0] = id;
      sd.kernels.push_back(std::move(k));
    }
    return sd;
  }
  throw InternalError("subdivision of " + F_.source + ": regions still not meshable after " +
                      std::to_string(opt_.max_repair_rounds) + " rounds of repair");
}

}  // namespace

Subdivision2D subdivide_face(const MedialObject& mo, const MedialSubdivision2DOptions& options,
                             MedialSubdivision2DStats* stats) {
  if (!mo.face || mo.dimension != 2) throw InvalidArgument("subdivide_face: needs a 2D medial object with its face");
  if (stats) *stats = {};
  Subdivider s(mo, options, stats);
  return s.run();
}

}  // namespace medmesh::subdivide
