// Contact forces: the pair and wall loops, which build each contact's geometry and hand
// it to the chosen contact model (contact/laws.hpp), then sum forces and torques.
#include "dem_core/contact/laws.hpp"
#include "dem_core/system.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace dem {

void DemSystem::compute_forces(bool advance_history) {
  const Index n = p_.size();
  if (gravity_.squaredNorm() > 0.0) {
    for (Index i = 0; i < n; ++i) p_.force.col(i) = p_.mass[i] * gravity_;
  } else {
    p_.force.setZero();
  }
  n_contacts_ = 0;
  worst_ = {};
  const double hist_dt = advance_history ? dt_ : 0.0;
  if (rotation_on()) p_.torque.setZero();
  with_contact_model(contact_, friction_on(), rotation_on(), [&](auto model, auto rotation) {
    using Model = decltype(model);
    constexpr bool Rotation = decltype(rotation)::value;
    // pair overlaps tracked only when watched; one material's coefficients kept in
    // registers (measured: ~6 % of the linear law's pair loop)
    const bool mixed = table_.size() > 1, watched = overlap_limit_ > 0.0;
    if (mixed) {
      watched ? pair_forces<Model, Rotation, true, true>(hist_dt)
              : pair_forces<Model, Rotation, false, true>(hist_dt);
    } else {
      watched ? pair_forces<Model, Rotation, true, false>(hist_dt)
              : pair_forces<Model, Rotation, false, false>(hist_dt);
    }
    if (!planes_.empty() || !meshes_.empty()) wall_forces<Model, Rotation>(hist_dt);
  });
  if (gas_on_) gas_forces();
}

void DemSystem::compute_pair_constants() {
  with_contact_model(contact_, friction_on(), rotation_on(), [&](auto model, auto) {
    using Model = decltype(model);
    if constexpr (Model::damping_per_pair) {
      pair_damping_.resize(static_cast<std::size_t>(nl_.n_pairs()));
      for (Index i = 0; nl_.built_for(p_.size()) && i < p_.size(); ++i)
        for (Index k = nl_.row_begin(i); k < nl_.row_end(i); ++k) {
          const Index j = nl_.partner(k);
          pair_damping_[static_cast<std::size_t>(k)] = Model::DampingLaw::pair_constant(
              table_.pair(p_.material[static_cast<std::size_t>(i)],
                          p_.material[static_cast<std::size_t>(j)]),
              p_.inv_mass[i] + p_.inv_mass[j]);
        }
    }
  });
  in_contact_.assign(static_cast<std::size_t>(history_.cols()), 0);
  for (Index k = 0; k < history_.cols(); ++k)
    in_contact_[static_cast<std::size_t>(k)] = (history_.col(k).array() != 0.0).any();
}

namespace {

/// A block of touching pairs as columns (one array per quantity): the pair loop gathers
/// them from the particles, runs the contact law over the columns in one loop the
/// compiler vectorises, then adds the forces in list order, so that every sum rounds as
/// in a pair-by-pair loop. 64 contacts: the block stays in the L1 cache.
constexpr int kBlock = 64;
// Several materials: each contact's pair coefficients, one column per coefficient.
constexpr int kCoefficients = sizeof(PairCoefficients) / sizeof(double);
static_assert(sizeof(PairCoefficients) == kCoefficients * sizeof(double), "PairCoefficients holds doubles only");

struct ContactColumns {
  Index pair[kBlock], row[kBlock];
  double coeffs[kCoefficients][kBlock];
  double d[3][kBlock], rsum[kBlock], v_rel[3][kBlock], spin_arm[3][kBlock], w_rel[3][kBlock];
  double r_i[kBlock], r_j[kBlock], inv_mass_sum[kBlock], rolling_inertia[kBlock];
  double pair_damping[kBlock], history[kMaxHistory][kBlock];
  double force[3][kBlock], arm[3][kBlock], rolling[3][kBlock], fn[kBlock], relative_overlap[kBlock];
};

DEM_KERNEL V3 column(const double (&a)[3][kBlock], int q) { return {a[0][q], a[1][q], a[2][q]}; }
DEM_KERNEL void set_column(double (&a)[3][kBlock], int q, const V3& v) {
  a[0][q] = v.x;
  a[1][q] = v.y;
  a[2][q] = v.z;
}

/// The contact law over the block's m contacts: no branch, no memory but the block's.
template <class Model, bool Rotation, bool Monitor, bool Mixed>
void evaluate_columns(ContactColumns& b, int m, const PairCoefficients& only, double hist_dt, double dt) {
  constexpr int W = Model::history_width;
  const PairCoefficients k = only;  // a local copy: no store to the block can change it
  for (int q = 0; q < m; ++q) {
    ContactPoint c;
    c.wall = false;
    const V3 d = column(b.d, q);
    const double r = std::sqrt(fused_dot(d, d));
    c.normal = d * (1.0 / r);  // from j to i
    c.overlap = b.rsum[q] - r;
    c.v_rel = column(b.v_rel, q);
    c.vn = fused_dot(c.v_rel, c.normal);
    c.r_i = b.r_i[q];
    c.r_j = b.r_j[q];
    if constexpr (Model::damping_per_pair) c.pair_damping = b.pair_damping[q];
    if constexpr (Model::effective_pair) {
      c.m_eff = 1.0 / b.inv_mass_sum[q];
      c.r_eff = c.r_i * c.r_j / b.rsum[q];
    }
    if constexpr (Rotation) c.spin_arm = column(b.spin_arm, q);
    if constexpr (Model::rolling) {
      c.w_rel = column(b.w_rel, q);
      c.rolling_inertia = b.rolling_inertia[q];
    }
    double h[W > 0 ? W : 1];
    for (int a = 0; a < W; ++a) h[a] = b.history[a][q];
    PairCoefficients kq = k;
    if constexpr (Mixed) {
      double values[kCoefficients];
      for (int f = 0; f < kCoefficients; ++f) values[f] = b.coeffs[f][q];
      std::memcpy(&kq, values, sizeof kq);
    }
    const ContactForces out = Model::template evaluate<Rotation>(c, kq, h, hist_dt, dt);
    for (int a = 0; a < W; ++a) b.history[a][q] = h[a];
    set_column(b.force, q, out.force);
    b.fn[q] = out.fn;
    // overlap / smaller diameter, for the overlap watch
    if constexpr (Monitor) b.relative_overlap[q] = c.overlap / (2.0 * (c.r_j < c.r_i ? c.r_j : c.r_i));
    // torque of the tangential force: (-r n) x f_t on both bodies
    if constexpr (Model::friction && Rotation) set_column(b.arm, q, fused_cross(c.normal, out.tangential));
    if constexpr (Model::rolling) set_column(b.rolling, q, out.rolling_torque);
  }
}

}  // namespace

template <class Model, bool Rotation, bool Monitor, bool Mixed>
void DemSystem::pair_forces(double hist_dt) {
  constexpr int W = Model::history_width;
  const Index n = p_.n_owned;
  double* f = p_.force.data();
  double* t = p_.torque.data();
  const double* x = p_.x.data();
  const double* v = p_.v.data();
  const double* w = p_.omega.data();
  const double* radius = p_.radius.data();
  const double* inv_mass = p_.inv_mass.data();
  double* hist = history_.data();
  std::uint8_t* in_contact = in_contact_.data();
  const std::int32_t* mat = p_.material.data();
  const PairCoefficients only = table_.pair(0, 0);  // (one material: the only pair)
  ContactColumns b;  // on the stack: provably apart from the particles' arrays
  int m = 0;
  Index touching = 0;
  Index open = -1;  // the row whose force and torque sums fi, ti are being added up
  V3 fi = V3::zero(), ti = V3::zero();
  LargestOverlap worst = worst_;  // a local copy: kept in registers
  const auto close_row = [&] {
    if (open < 0) return;
    (V3::load(f + 3 * open) + fi).store(f + 3 * open);
    if constexpr (Rotation) (V3::load(t + 3 * open) + ti).store(t + 3 * open);
  };
  const auto run_block = [&](int m) {
    for (int q = 0; q < m; ++q) {  // gather
      const Index i = b.row[q], j = nl_.partner(b.pair[q]);
      const double ri = radius[i], rj = radius[j];
      set_column(b.d, q, V3::load(x + 3 * i) - V3::load(x + 3 * j));
      b.rsum[q] = ri + rj;
      set_column(b.v_rel, q, V3::load(v + 3 * i) - V3::load(v + 3 * j));
      b.r_i[q] = ri;
      b.r_j[q] = rj;
      if constexpr (Model::effective_pair) b.inv_mass_sum[q] = inv_mass[i] + inv_mass[j];
      if constexpr (Model::damping_per_pair) b.pair_damping[q] = pair_damping_[static_cast<std::size_t>(b.pair[q])];
      if constexpr (Mixed) {
        double values[kCoefficients];
        std::memcpy(values, &table_.pair(mat[i], mat[j]), sizeof values);
        for (int f = 0; f < kCoefficients; ++f) b.coeffs[f][q] = values[f];
      }
      const V3 wi = V3::load(w + 3 * i), wj = V3::load(w + 3 * j);
      if constexpr (Rotation) set_column(b.spin_arm, q, fused_minus_scaled(ri * wi, -rj, wj));  // r_i w_i + r_j w_j
      if constexpr (Model::rolling) {
        set_column(b.w_rel, q, wi - wj);
        b.rolling_inertia[q] = 1.0 / (1.0 / inertia_about_contact(p_.mass[i], ri) +
                                      1.0 / inertia_about_contact(p_.mass[j], rj));
      }
      for (int a = 0; a < W; ++a) b.history[a][q] = hist[b.pair[q] * W + a];
    }
    evaluate_columns<Model, Rotation, Monitor, Mixed>(b, m, only, hist_dt, dt_);
    for (int q = 0; q < m; ++q) {  // scatter, in list order
      const Index i = b.row[q], j = nl_.partner(b.pair[q]);
      if (i != open) {
        close_row();
        open = i;
        fi = ti = V3::zero();
      }
      for (int a = 0; a < W; ++a) hist[b.pair[q] * W + a] = b.history[a][q];
      touching += b.fn[q] > 0.0;
      if constexpr (Monitor) worst.note(b.relative_overlap[q], i);
      if constexpr (Model::friction && Rotation) {
        const V3 arm = column(b.arm, q);
        ti = fused_minus_scaled(ti, b.r_i[q], arm);
        fused_minus_scaled(V3::load(t + 3 * j), b.r_j[q], arm).store(t + 3 * j);
      }
      if constexpr (Model::rolling) {
        const V3 rolling = column(b.rolling, q);
        ti += rolling;
        (V3::load(t + 3 * j) - rolling).store(t + 3 * j);
      }
      const V3 force = column(b.force, q);
      fi += force;
      (V3::load(f + 3 * j) - force).store(f + 3 * j);
    }
  };
  for (Index i = 0; i < n; ++i) {
    const V3 xi = V3::load(x + 3 * i);
    const double ri = radius[i];
    for (Index k = nl_.row_begin(i), end = nl_.row_end(i); k < end; ++k) {
      // the touching pairs join the block, without a branch per pair
      const Index j = nl_.partner(k);
      const V3 d = xi - V3::load(x + 3 * j);
      const double rsum = ri + radius[j];
      const bool on = fused_dot(d, d) < rsum * rsum;
      b.pair[m] = k;
      b.row[m] = i;
      m += on;
      if constexpr (W > 0)
        if (on != static_cast<bool>(in_contact[k])) {  // a contact began or ended
          in_contact[k] = on;
          if (!on) std::fill(hist + k * W, hist + (k + 1) * W, 0.0);
        }
      if (m == kBlock) {
        run_block(m);
        m = 0;
      }
    }
  }
  run_block(m);
  close_row();
  worst_ = worst;
  n_contacts_ += touching;
}

void DemSystem::find_wall_contacts(Index i, std::vector<WallContact>& out) const {
  const Vec3 xi = p_.x.col(i);
  const double ri = p_.radius[i];
  for (std::size_t w = 0; w < planes_.size(); ++w) {
    const double dist = planes_[w].normal.dot(xi - planes_[w].point);
    if (dist < ri) out.push_back({planes_[w].normal, ri - dist, static_cast<std::int64_t>(w) << 32});
  }
  for (std::size_t m = 0; m < meshes_.size(); ++m)
    if (mesh_active_[m]) meshes_[m].contacts(xi, ri, static_cast<std::int64_t>(planes_.size() + m) << 32, out);
}

template <class Model, bool Rotation>
void DemSystem::wall_forces(double hist_dt) {
  constexpr int W = Model::history_width;
  wall_load_.setZero(3, static_cast<Index>(planes_.size() + meshes_.size()));
  ContactPoint c;
  c.wall = true;
  c.r_j = 0.0;
  for (const Index i : wall_near_) {
    scratch_.clear();
    find_wall_contacts(i, scratch_);
    if (scratch_.empty()) {
      if constexpr (W > 0) wall_slots_.release(i);  // its wall contacts, if any, are over
      continue;
    }
    std::int32_t block = -1;  // last step's slots of row i, if it touched a wall
    const std::int64_t* keys = nullptr;
    if constexpr (W > 0) {
      block = wall_slots_.block(i);
      if (block >= 0) keys = wall_slots_.keys(block);
    }
    const double ri = p_.radius[i];
    const PairCoefficients* coeffs = &table_.pair(p_.material[static_cast<std::size_t>(i)], 0);
    c.v_rel = V3::load(p_.v.col(i).data());
    c.r_i = ri;
    c.r_eff = ri;
    c.m_eff = p_.mass[i];
    if constexpr (Rotation) c.spin_arm = ri * V3::load(p_.omega.col(i).data());
    if constexpr (Model::rolling) {
      c.w_rel = V3::load(p_.omega.col(i).data());
      c.rolling_inertia = inertia_about_contact(p_.mass[i], ri);
    }
    V3 fi = V3::zero(), ti = V3::zero();
    // histories of this step's contacts, matched to last step's slots by key; a contact
    // that moved onto a neighbouring triangle of the same mesh keeps its history
    double new_hist[kWallSlots][W > 0 ? W : 1];
    Vec3 new_normal[kWallSlots];
    std::int64_t new_key[kWallSlots];
    int used = 0;
    for (const WallContact& wc : scratch_) {
      c.normal = V3::load(wc.normal.data());
      c.overlap = wc.overlap;
      c.vn = fused_dot(c.v_rel, c.normal);
      double h[W > 0 ? W : 1] = {};
      if constexpr (W > 0) {
        int match = -1;
        for (int q = 0; keys && q < kWallSlots && match < 0; ++q)
          if (keys[q] == wc.key) match = q;
        for (int q = 0; keys && q < kWallSlots && match < 0; ++q)
          if (keys[q] != -1 && (keys[q] >> 32) == (wc.key >> 32) &&
              Eigen::Map<const Vec3>(wall_slots_.normal(block, q)).dot(wc.normal) > 0.9)
            match = q;
        if (match >= 0) std::copy_n(wall_slots_.history(block, match), W, h);
      }
      const ContactForces out = Model::template evaluate<Rotation>(
          c, coeffs[wall_material(wc.key >> 32)], h, hist_dt, dt_);
      n_contacts_ += out.fn > 0.0;
      worst_.note(wc.overlap / (2.0 * ri), i);
      if constexpr (Model::friction && Rotation)
        ti = fused_minus_scaled(ti, ri, fused_cross(c.normal, out.tangential));
      if constexpr (Model::rolling) ti += out.rolling_torque;
      if constexpr (W > 0) {
        if (used < kWallSlots) {
          std::copy_n(h, W, new_hist[used]);
          new_key[used] = wc.key;
          new_normal[used] = wc.normal;
          ++used;
        }
      }
      fi += out.force;
      wall_load_.col(wc.key >> 32) -= Vec3(out.force.x, out.force.y, out.force.z);
    }
    (V3::load(p_.force.col(i).data()) + fi).store(p_.force.col(i).data());
    if constexpr (Rotation) (V3::load(p_.torque.col(i).data()) + ti).store(p_.torque.col(i).data());
    if constexpr (W > 0) {
      block = wall_slots_.acquire(i);
      std::int64_t* slot_keys = wall_slots_.keys(block);
      for (int q = 0; q < kWallSlots; ++q) {
        slot_keys[q] = q < used ? new_key[q] : -1;
        if (q < used) {
          std::copy_n(new_hist[q], W, wall_slots_.history(block, q));
          Eigen::Map<Vec3>(wall_slots_.normal(block, q)) = new_normal[q];
        }
      }
    }
  }
}

}  // namespace dem
