// What a run reports about itself: memory held and the elastic energy in its contacts.
#include "dem_core/contact/laws.hpp"
#include "dem_core/system.hpp"

namespace dem {

std::size_t DemSystem::memory_bytes() const {
  const std::size_t n = static_cast<std::size_t>(p_.size());
  const std::size_t doubles = n * (5 * 3 + 5) + static_cast<std::size_t>(
      gas_.velocity.size() + gas_.pressure_gradient.size() + gas_.force.size() +
      gas_.fraction.size() + gas_.scale.size()) + static_cast<std::size_t>(
      history_.size() + history_prev_.size());
  return sizeof(double) * doubles + wall_slots_.memory_bytes() +
         sizeof(std::int64_t) * p_.id.capacity() +
         sizeof(std::int32_t) * p_.material.capacity() + sizeof(Index) * wall_near_.capacity() +
         sizeof(double) * pair_damping_.capacity() + in_contact_.capacity() +
         nl_.memory_bytes() + nl_prev_.memory_bytes();
}

double DemSystem::contact_energy() const {
  double e = 0.0;
  const bool listed = nl_.built_for(p_.size()) && (!friction_on() || history_.cols() == nl_.n_pairs());
  with_contact_model(contact_, friction_on(), rotation_on(), [&](auto model, auto) {
    using Model = decltype(model);
    constexpr int W = Model::history_width;
    const double none[W > 0 ? W : 1] = {};
    const auto pair = [&](Index i, Index j) -> const PairCoefficients& {
      return table_.pair(p_.material[static_cast<std::size_t>(i)], p_.material[static_cast<std::size_t>(j)]);
    };
    for (Index i = 0; i < p_.n_owned && listed; ++i)
      for (Index k = nl_.row_begin(i); k < nl_.row_end(i); ++k) {
        const Index j = nl_.partner(k);
        const double ri = p_.radius[i], rj = p_.radius[j];
        const double overlap = ri + rj - (p_.x.col(i) - p_.x.col(j)).norm();
        const double share = j < p_.n_owned ? 1.0 : 0.5;  // a ghost's owner counts half
        e += share * Model::energy(overlap, ri * rj / (ri + rj), pair(i, j),
                                   W > 0 ? &history_(0, k) : none);
      }
    std::vector<WallContact> found;
    for (Index i = 0; i < p_.n_owned; ++i) {
      found.clear();
      find_wall_contacts(i, found);
      for (const WallContact& c : found) {
        const double* h = none;
        const std::int32_t b = W > 0 && wall_slots_.enabled() ? wall_slots_.block(i) : -1;
        for (int q = 0; b >= 0 && q < kWallSlots; ++q)
          if (wall_slots_.keys(b)[q] == c.key) h = wall_slots_.history(b, q);
        const int mw = wall_material_[static_cast<std::size_t>(c.key >> 32)];
        e += Model::energy(c.overlap, p_.radius[i],
                           table_.pair(p_.material[static_cast<std::size_t>(i)], mw), h);
      }
    }
  });
  return e;
}

}  // namespace dem
