#pragma once
// The contact laws a simulation can choose, and the dispatch that runs a kernel with the
// chosen one. Adding a law: its header, one line here, its value in the law's enum
// (materials.hpp) and its name in the bindings (bindings/contact.cpp) and in Python
// (dem_core/contact.py).
#include "dem_core/contact/model.hpp"
#include "dem_core/contact/rolling_constant.hpp"
#include "dem_core/contact/rolling_epsd.hpp"
#include <type_traits>

namespace dem {

template <class Rolling>
using LinearModel = ContactModel<LinearNormal, LinearDamping, IncrementalSpring, Rolling>;
template <class Rolling>
using HertzMindlinModel = ContactModel<HertzNormal, HertzDamping, MindlinSpring, Rolling>;
using LinearFrictionless = ContactModel<LinearNormal, LinearDamping, NoTangential, NoRolling>;
using HertzFrictionless = ContactModel<HertzNormal, HertzDamping, NoTangential, NoRolling>;

namespace detail {
template <template <class> class Frictional, class Frictionless, class F>
void with_rolling(RollingLaw rolling, bool friction, bool rotation, F&& f) {
  if (!friction) return f(Frictionless{}, std::false_type{});
  if (!rotation) return f(Frictional<NoRolling>{}, std::false_type{});
  switch (rolling) {
    case RollingLaw::none: return f(Frictional<NoRolling>{}, std::true_type{});
    case RollingLaw::constant: return f(Frictional<ConstantRollingTorque>{}, std::true_type{});
    case RollingLaw::epsd: return f(Frictional<EpsdRolling>{}, std::true_type{});
  }
}
}  // namespace detail

/// Calls f(Model{}, std::bool_constant<Rotation>{}) with the model the settings choose
/// (without friction: no tangential force, no rotation, no rolling resistance).
template <class F>
void with_contact_model(const ContactSettings& s, bool friction, bool rotation, F&& f) {
  if (s.law == NormalLaw::linear)
    detail::with_rolling<LinearModel, LinearFrictionless>(s.rolling, friction, rotation, f);
  else
    detail::with_rolling<HertzMindlinModel, HertzFrictionless>(s.rolling, friction, rotation, f);
}

/// History values per contact of the chosen law (0 without friction).
inline int history_width(const ContactSettings& s, bool friction) {
  int width = 0;
  with_contact_model(s, friction, true, [&](auto model, auto) { width = decltype(model)::history_width; });
  return width;
}

}  // namespace dem
