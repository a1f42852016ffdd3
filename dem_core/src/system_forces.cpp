// Contact forces: the pair and wall loops, which build each contact's geometry and hand
// it to the chosen contact model (contact/laws.hpp), then sum forces and torques.
#include "dem_core/contact/laws.hpp"
#include "dem_core/system.hpp"

#include <algorithm>
#include <cmath>

namespace dem {

void DemSystem::compute_forces(bool advance_history) {
  const Index n = p_.size();
  if (gravity_.squaredNorm() > 0.0) {
    for (Index i = 0; i < n; ++i) p_.force.col(i) = p_.mass[i] * gravity_;
  } else {
    p_.force.setZero();
  }
  n_contacts_ = 0;
  worst_overlap_ = 0.0;
  worst_row_ = -1;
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
}

template <class Model, bool Rotation, bool Monitor, bool Mixed>
void DemSystem::pair_forces(double hist_dt) {
  constexpr int W = Model::history_width;
  const Index n = p_.n_owned;
  double* f = p_.force.data();
  double* t = p_.torque.data();
  const double* x = p_.x.data();
  const double* v = p_.v.data();
  const double* w = p_.omega.data();
  double* hist = history_.data();
  const std::int32_t* mat = p_.material.data();
  const PairCoefficients only = table_.pair(0, 0);  // (one material: the only pair)
  Index touching = 0;
  for (Index i = 0; i < n; ++i) {
    const Vec3 xi(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
    const double ri = p_.radius[i];
    const PairCoefficients* coeffs = &table_.pair(mat[i], 0);  // material i's row
    Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
    for (Index k = nl_.row_begin(i), end = nl_.row_end(i); k < end; ++k) {
      const Index j = nl_.partner(k);
      const Vec3 d = xi - Vec3(x[3 * j], x[3 * j + 1], x[3 * j + 2]);
      const double rj = p_.radius[j];
      const double rsum = ri + rj;
      const double r2 = fused_dot(d, d);
      if (r2 >= rsum * rsum) {
        if constexpr (W > 0) std::fill(hist + k * W, hist + (k + 1) * W, 0.0);  // contact over
        continue;
      }
      const double r = std::sqrt(r2);
      ContactPoint c;
      c.wall = false;
      c.normal = d * (1.0 / r);  // from j to i
      c.overlap = rsum - r;
      c.v_rel = Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]) - Vec3(v[3 * j], v[3 * j + 1], v[3 * j + 2]);
      c.vn = fused_dot(c.v_rel, c.normal);
      c.r_i = ri;
      c.r_j = rj;
      c.inv_mass_sum = p_.inv_mass[i] + p_.inv_mass[j];
      if constexpr (Model::damping_per_pair) c.pair_damping = pair_damping_[static_cast<std::size_t>(k)];
      if constexpr (Model::effective_pair) {
        c.m_eff = 1.0 / c.inv_mass_sum;
        c.r_eff = ri * rj / rsum;
      }
      const Vec3 wi(w[3 * i], w[3 * i + 1], w[3 * i + 2]), wj(w[3 * j], w[3 * j + 1], w[3 * j + 2]);
      if constexpr (Rotation) c.spin_arm = fused_minus_scaled(ri * wi, -rj, wj);  // r_i w_i + r_j w_j
      if constexpr (Model::rolling) {
        c.w_rel = wi - wj;
        c.rolling_inertia = 1.0 / (1.0 / inertia_about_contact(p_.mass[i], ri) +
                                   1.0 / inertia_about_contact(p_.mass[j], rj));
      }
      const ContactForces out =
          Model::template evaluate<Rotation>(c, Mixed ? coeffs[mat[j]] : only, hist + k * W, hist_dt, dt_);
      touching += out.fn > 0.0;
      if constexpr (Monitor) note_overlap(c.overlap, 2.0 * std::min(ri, rj), i);
      if constexpr (Model::friction && Rotation) {
        const Vec3 arm = fused_cross(c.normal, out.tangential);  // torque = (-r n) x ft on both
        ti = fused_minus_scaled(ti, ri, arm);
        for (int a = 0; a < 3; ++a) t[3 * j + a] = std::fma(-rj, arm[a], t[3 * j + a]);
      }
      if constexpr (Model::rolling) {
        ti += out.rolling_torque;
        for (int a = 0; a < 3; ++a) t[3 * j + a] -= out.rolling_torque[a];
      }
      fi += out.force;
      f[3 * j] -= out.force[0];
      f[3 * j + 1] -= out.force[1];
      f[3 * j + 2] -= out.force[2];
    }
    f[3 * i] += fi[0];
    f[3 * i + 1] += fi[1];
    f[3 * i + 2] += fi[2];
    if constexpr (Rotation) {
      t[3 * i] += ti[0];
      t[3 * i + 1] += ti[1];
      t[3 * i + 2] += ti[2];
    }
  }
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
    meshes_[m].contacts(xi, ri, static_cast<std::int64_t>(planes_.size() + m) << 32, out);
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
    std::int64_t* keys = W > 0 ? &wall_key_[static_cast<std::size_t>(i * kWallSlots)] : nullptr;
    if (scratch_.empty()) {
      if constexpr (W > 0)
        if (keys[0] != -1) std::fill(keys, keys + kWallSlots, -1);
      continue;
    }
    const double ri = p_.radius[i];
    const PairCoefficients* coeffs = &table_.pair(p_.material[static_cast<std::size_t>(i)], 0);
    c.v_rel = p_.v.col(i);
    c.r_i = ri;
    c.r_eff = ri;
    c.m_eff = p_.mass[i];
    c.inv_mass_sum = p_.inv_mass[i];
    if constexpr (Rotation) c.spin_arm = ri * p_.omega.col(i);
    if constexpr (Model::rolling) {
      c.w_rel = p_.omega.col(i);
      c.rolling_inertia = inertia_about_contact(p_.mass[i], ri);
    }
    Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
    // histories of this step's contacts, matched to last step's slots by key; a contact
    // that moved onto a neighbouring triangle of the same mesh keeps its history
    double new_hist[kWallSlots][W > 0 ? W : 1];
    Vec3 new_normal[kWallSlots];
    std::int64_t new_key[kWallSlots];
    int used = 0;
    for (const WallContact& wc : scratch_) {
      c.normal = wc.normal;
      c.overlap = wc.overlap;
      c.vn = fused_dot(c.v_rel, wc.normal);
      double h[W > 0 ? W : 1] = {};
      if constexpr (W > 0) {
        const Index base = i * kWallSlots;
        int match = -1;
        for (int q = 0; q < kWallSlots && match < 0; ++q)
          if (keys[q] == wc.key) match = q;
        for (int q = 0; q < kWallSlots && match < 0; ++q)
          if (keys[q] != -1 && (keys[q] >> 32) == (wc.key >> 32) &&
              wall_normal_.col(base + q).dot(wc.normal) > 0.9)
            match = q;
        if (match >= 0) std::copy_n(&wall_history_(0, base + match), W, h);
      }
      const ContactForces out = Model::template evaluate<Rotation>(
          c, coeffs[wall_material(wc.key >> 32)], h, hist_dt, dt_);
      n_contacts_ += out.fn > 0.0;
      note_overlap(wc.overlap, 2.0 * ri, i);
      if constexpr (Model::friction && Rotation)
        ti = fused_minus_scaled(ti, ri, fused_cross(wc.normal, out.tangential));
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
      wall_load_.col(wc.key >> 32) -= out.force;
    }
    p_.force.col(i) += fi;
    if constexpr (Rotation) p_.torque.col(i) += ti;
    if constexpr (W > 0) {
      const Index base = i * kWallSlots;
      for (int q = 0; q < kWallSlots; ++q) {
        keys[q] = q < used ? new_key[q] : -1;
        if (q < used) {
          std::copy_n(new_hist[q], W, &wall_history_(0, base + q));
          wall_normal_.col(base + q) = new_normal[q];
        }
      }
    }
  }
}

}  // namespace dem
