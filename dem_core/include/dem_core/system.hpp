#pragma once
// The DEM system: particles, walls, contact law, neighbour list and the time loop.
#include "dem_core/contact/materials.hpp"
#include "dem_core/contact_history.hpp"
#include "dem_core/drag.hpp"
#include "dem_core/handover.hpp"
#include "dem_core/neighbor_list.hpp"
#include "dem_core/particles.hpp"
#include "dem_core/wall_slots.hpp"
#include "dem_core/walls.hpp"
#include <vector>

namespace dem {

/// Velocity Verlet ("kick-drift-kick", second order): half kick with F(t), drift,
/// forces at t + dt from the drifted positions and half-kicked velocities, half kick.
/// The contact law (contact/laws.hpp) is chosen once, from the settings. Without
/// friction in any material pair there is no torque, so neither tangential history nor
/// rotation is stored or integrated. With friction, rotation can be switched off on its
/// own (set_rotation(false), not with a rolling law): the particles then slide without
/// spinning (no torques are summed or integrated, the contact point moves with the centre).
class DemSystem {
 public:
  DemSystem(const ContactSettings& contact, const Vec3& gravity, double dt, double skin);

  Particles& particles() { return p_; }
  const Particles& particles() const { return p_; }
  const ContactSettings& contact() const { return contact_; }
  const MaterialTable& materials() const { return table_; }

  /// `materials` (empty: all 0) gives each sphere's row of the material table.
  Index add_particles(const Eigen::Ref<const Mat3X>& x, const Eigen::Ref<const Mat3X>& v,
                      const Eigen::Ref<const Eigen::VectorXd>& radius,
                      const Eigen::Ref<const Eigen::VectorXd>& density,
                      const std::vector<std::int64_t>& ids = {},
                      const std::vector<std::int32_t>& materials = {});
  /// Walls; material -1 takes the settings' wall material.
  void add_plane(const Vec3& point, const Vec3& normal, int material = -1);
  void add_mesh(TriangleMesh mesh, int material = -1);
  /// An inactive triangle wall touches nothing (an orifice's closure, removed when it
  /// opens); its contacts end as if the particles had left it.
  void set_mesh_active(std::size_t mesh, bool active);
  /// Call after changing particle state from outside (positions, radii, velocities):
  /// forces, neighbour list and wall bins are rebuilt before the next step.
  void invalidate() { forces_valid_ = false; list_valid_ = false; }
  /// Rebuild the neighbour list before the next step, keeping the forces. A checkpoint
  /// does this so that the run it is taken from and the run restarted from it build
  /// their lists at the same step, from the same positions, in the same order.
  void invalidate_list() { list_valid_ = false; }
  /// Remove owned particles by row (e.g. those that left through an outlet): their
  /// contacts end, everyone else keeps their springs. Returns the number removed.
  Index remove_particles(std::vector<Index> rows);
  /// Time and step count of a restarted run.
  void set_clock(double time, std::int64_t steps);

  /// Stability monitor: a step whose largest overlap exceeds `limit` x the smaller
  /// diameter of its contact stops step() after that step (0: off). Explicit
  /// integration past its stability limit grows overlaps exponentially, so this fires
  /// long before positions become NaN or inf.
  void set_overlap_limit(double limit);
  double overlap_limit() const { return overlap_limit_; }
  bool overlap_exceeded() const { return overlap_exceeded_; }
  /// Largest overlap / smaller diameter at the last force evaluation, and the row of
  /// (one of) the particles that has it (-1 without contacts). Pair contacts are
  /// tracked only while the monitor is on (its cost is then nothing when off).
  double largest_overlap() const { return worst_.relative; }
  Index largest_overlap_row() const { return worst_.row; }
  /// Forces at the current state if none are held (e.g. to check a new packing).
  void ensure_forces() { if (!forces_valid_ || !list_valid_) prepare(!forces_valid_); }
  /// The force and torque arrays hold the last step's values (restored from a
  /// checkpoint or a hand-over): use them for the next half kick instead of
  /// recomputing. Verlet evaluates damping at half-step velocities, so recomputing
  /// from full-step velocities would not continue a run bit for bit.
  void set_forces_current();

  void step(Index n);
  /// One step in two halves, for a parallel run that refreshes its ghosts in between:
  /// begin_step kicks and drifts the owned rows and says whether one left its skin;
  /// after the ranks agreed on a rebuild (and redistributed) finish_step rebuilds the
  /// list if asked, computes the forces and completes the kick. Returns true if the
  /// step exceeded the overlap limit. step(n) is exactly n such steps.
  /// begin_step returns kListStale when a particle left its skin, kHandoverStale
  /// when one moved more than half the hand-over skin since the last redistribute
  /// (parallel runs: the ghosts were chosen that far out), else 0.
  static constexpr int kListStale = 1, kHandoverStale = 2;
  int begin_step();
  bool finish_step(bool rebuild);
  /// Parallel runs: ghosts reach `skin` further than the list, so the ranks
  /// redistribute only when a particle moved more than skin/2 since the last
  /// redistribute (0: off, the serial default).
  void set_handover_skin(double skin);

  /// Hand-over blocks for parallel runs, one row per particle (numpy (n, cols)), with
  /// the columns of handover.hpp: motion (what ghosts need every step), ghost, migrant
  /// and, with gas forces on, the migrant with the gas state.
  using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Block pack(const std::vector<Index>& rows, Index cols) const;
  /// Overwrite the ghost rows' motion from a (ghosts, motion_cols) block.
  void set_ghost_motion(const Eigen::Ref<const Block>& motion);
  /// Replace this rank's particles at a rebuild: keep the owned rows with keep[i],
  /// append `arrivals` (migrant blocks) as owned rows and `ghosts` (ghost blocks) as
  /// the new ghost rows. Kept rows keep their forces and history (pairs' by ids,
  /// placed at the next build: a pair no longer listed ends); arrivals bring theirs
  /// through add_history.
  void redistribute(const std::vector<char>& keep, const Eigen::Ref<const Block>& arrivals,
                    const std::vector<std::int64_t>& arrival_ids,
                    const Eigen::Ref<const Block>& ghosts,
                    const std::vector<std::int64_t>& ghost_ids);
  /// Put the owned rows in a new order: row k becomes old row order[k] (a permutation
  /// of [0, n_owned); ghosts stay). Particles, their forces, held gas state and wall
  /// histories move with their rows; pair histories go by ids and are placed at the
  /// list build before the next step. A spatial order makes the pair loop's reads of
  /// the partners' rows local in memory.
  void reorder(const std::vector<Index>& order);
  /// History of the pairs and wall contacts that involve any of `rows` (what a
  /// migrating particle takes along).
  std::vector<PairHistory> pair_history_of(const std::vector<Index>& rows);
  std::vector<WallHistory> wall_history_of(const std::vector<Index>& rows) const;
  /// Add history by ids: pairs' is placed at the next list build where listed (others
  /// are dropped, e.g. those of particles elsewhere), walls' at once in free slots of
  /// particles present here.
  void add_history(const std::vector<PairHistory>& pairs, const std::vector<WallHistory>& walls);

  double dt() const { return dt_; }
  void set_dt(double dt);
  double skin() const { return nl_.skin(); }
  void set_skin(double skin);
  double time() const { return time_; }
  std::int64_t steps() const { return steps_; }
  std::int64_t list_builds() const { return builds_; }
  Index n_pairs() const { return nl_.n_pairs(); }
  const Vec3& gravity() const { return gravity_; }
  bool friction_on() const { return friction_; }
  /// History values per contact (tangential spring, rolling spring; 0 without friction).
  int history_width() const { return width_; }
  /// Particles spin (integrate torques) only with friction and rotation on (default).
  /// Switching it off zeroes the angular velocities and torques; a rolling law refuses it.
  void set_rotation(bool on);
  bool rotation_on() const { return friction_on() && rotation_; }

  /// Elastic energy stored in the springs of current contacts.
  double contact_energy() const;
  /// Contacts carrying a normal force (> 0) at the last force evaluation.
  Index n_contacts() const { return n_contacts_; }
  /// History of all contacts that hold some, keyed by ids.
  std::vector<PairHistory> pair_history();
  std::vector<WallHistory> wall_history() const;
  /// Put history back (after a restart or a change of rows): pairs' is matched to
  /// pairs at the next neighbour-list build, walls' is placed at once. Every id must
  /// be present; a pair that is no longer listed is dropped.
  void set_pair_history(std::vector<PairHistory> history);
  void set_wall_history(const std::vector<WallHistory>& history);

  /// Gas forces, for coupled runs. Per particle the coupling sets the gas velocity,
  /// gas fraction and pressure gradient at its centre (held between couplings) and the
  /// coarse-grain scale s (1: resolved); every step then adds
  /// grain_drag(u_gas - v) - V grad p, evaluated with the current velocity, and keeps
  /// it in `force` for the momentum the gas receives. Off (and free) until enabled.
  /// Options: without the pressure-gradient force only the drag is applied; with
  /// `hold`, the force evaluated at the last coupling (refresh_gas_forces) is applied
  /// unchanged at every step until the next one, instead of being re-evaluated with
  /// each step's velocity (cheaper; explicit in the drag over a whole gas step).
  struct GasCoupling {
    Mat3X velocity, pressure_gradient, force;
    Eigen::VectorXd fraction, scale;
  };
  struct GasForceOptions {
    bool pressure_gradient = true;
    bool hold = false;
  };
  void enable_gas(DragLaw law, const GasProperties& gas, GasForceOptions options);
  const GasForceOptions& gas_options() const { return gas_options_; }
  bool gas_on() const { return gas_on_; }
  /// After the coupling changed the gas state at the particles: replace the gas part
  /// of the current forces (contacts are not recomputed, no history advances).
  void refresh_gas_forces();
  GasCoupling& gas() { return gas_; }

  /// Force the particles exert on each wall in the last force evaluation (planes in
  /// the order added, then triangle surfaces), one column per wall.
  const Mat3X& wall_loads() const { return wall_load_; }

  /// Heap bytes held by particles, neighbour lists, histories and wall slots.
  std::size_t memory_bytes() const;
  /// Contact histories held (per listed pair and per wall slot); 0 without friction.
  Index history_size() const { return width_ ? history_.cols() + wall_slots_.slots() : 0; }

 private:
  static constexpr int kWallSlots = WallSlots::kSlots;

  void prepare(bool with_forces);
  /// Keep the rows with keep[i] (particles and their held gas state), in order.
  void compact_rows(const std::vector<char>& keep);
  /// Wall-contact history for every row (a block per row at a wall), only with
  /// friction and walls.
  void size_wall_slots();
  void refresh_list();
  void place_pending_history();
  /// The listed pairs' history, by ids, joins the pending history (the rows are about
  /// to change).
  void pair_history_to_pending();
  /// History of the listed pairs with mark[i] or mark[j] set.
  std::vector<PairHistory> pair_history_marked(const std::vector<char>& mark);
  void compute_forces(bool advance_history);
  template <class Model, bool Rotation, bool Monitor, bool Mixed> void pair_forces(double hist_dt);
  /// The damping law's per-pair constants of the listed pairs (at each list build), and
  /// which listed pairs hold a history.
  void compute_pair_constants();
  template <class Model, bool Rotation> void wall_forces(double hist_dt);
  /// Appends the contacts of particle i with every wall to `out`.
  void find_wall_contacts(Index i, std::vector<WallContact>& out) const;
  /// Material of wall w (planes in order, then meshes).
  int wall_material(std::int64_t w) const { return wall_material_[static_cast<std::size_t>(w)]; }
  void gas_forces();
  void evaluate_gas_forces();
  void size_gas_arrays();
  void kick(double h);
  /// Moves particles; true once one has left its neighbour-list skin.
  int drift(double h);

  ContactSettings contact_;
  MaterialTable table_;
  bool friction_;
  int width_;  // history values per contact
  Vec3 gravity_;
  double dt_;
  Particles p_;
  std::vector<PlaneWall> planes_;
  std::vector<TriangleMesh> meshes_;
  std::vector<char> mesh_active_;  // one per mesh
  std::vector<int> wall_material_;  // per wall: planes, then meshes
  NeighborList nl_, nl_prev_;
  Mat3X x_at_handover_;  // owned positions at the last redistribute
  double handover_limit2_ = 0.0;  // (hand-over skin / 2)^2, 0: off
  Eigen::MatrixXd history_, history_prev_;  // width_ x pairs of nl_, only with friction
  std::vector<double> pair_damping_;  // per pair of nl_, where the damping law has one
  // per pair of nl_ (laws with history): 1 while the pair touches, so that its history is
  // reset once, when the contact ends (a pair apart holds a zero history)
  std::vector<std::uint8_t> in_contact_;
  std::vector<PairHistory> pending_history_;  // set_pair_history, until the next build
  WallSlots wall_slots_;  // histories of the wall contacts, only with friction and walls
  std::vector<WallContact> scratch_;
  Mat3X wall_load_;
  std::vector<Index> wall_near_;  // rows within reach of some wall at the last build
  bool gas_on_ = false;
  DragLaw drag_law_ = DragLaw::di_felice;
  GasProperties gas_props_;
  GasForceOptions gas_options_;
  GasCoupling gas_;
  double time_ = 0.0;
  std::int64_t steps_ = 0, builds_ = 0;
  Index n_contacts_ = 0;
  double overlap_limit_ = 0.0;
  /// The step's largest overlap relative to the smaller diameter, and its row.
  struct LargestOverlap {
    double relative = 0.0;
    Index row = -1;
    void note(double r, Index at) {
      if (r > relative) {
        relative = r;
        row = at;
      }
    }
  } worst_;
  bool overlap_exceeded_ = false;
  bool forces_valid_ = false, list_valid_ = false;
  bool rotation_ = true;
};

}  // namespace dem
