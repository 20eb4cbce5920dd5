// BFS over agent states. For Layout: the 4 * size^2 poses with the three actions that can change them. For a
// Minigrid task: (world, pose) states, where a world is everything but the pose that a step reads or writes (the
// carried object, the tracked target, the cells that differ from the start layout). Each state's successors come
// from the task's own step (RulesStep) on a scratch plane, one action at a time, minus what the pruning rules
// (Pruning, Search::Worth) prove useless; a door opened or a box's content taken is one move of two actions, queued
// a layer further on. Worlds are interned (bytes -> id, a hash table over an arena); each world has a bitmap of its
// visited poses, so a state costs a bit, its queue entry and its share of its world (about 60 bytes at most).
#include "engine/shortest_path.h"

#include <array>
#include <cstdint>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "engine/actions.h"
#include "engine/cell.h"
#include "engine/direction.h"
#include "engine/tasks/rules/family_rules.h"

namespace gridppo::engine {

std::optional<int> ShortestPath(const Layout& layout) {
  constexpr int kDx[4] = {1, 0, -1, 0};
  constexpr int kDy[4] = {0, 1, 0, -1};
  const int n = layout.size;
  const int gx = n - 2, gy = n - 2;
  constexpr int kMaxStates = Layout::kMaxCells * 4;
  std::array<int16_t, kMaxStates> dist;
  dist.fill(-1);
  std::array<int16_t, kMaxStates> queue;
  auto id = [n](int x, int y, int d) { return (y * n + x) * 4 + d; };
  int head = 0, tail = 0;
  const int start = id(1, 1, 0);
  dist[start] = 0;
  queue[tail++] = static_cast<int16_t>(start);
  while (head < tail) {
    const int s = queue[head++];
    const int d = s & 3, cell = s >> 2, x = cell % n, y = cell / n;
    const int next_dist = dist[s] + 1;
    const int fx = x + kDx[d], fy = y + kDy[d];
    if (!layout.IsWall(fx, fy)) {
      if (fx == gx && fy == gy) return next_dist;
      const int t = id(fx, fy, d);
      if (dist[t] < 0) {
        dist[t] = static_cast<int16_t>(next_dist);
        queue[tail++] = static_cast<int16_t>(t);
      }
    }
    for (int nd : {(d + 3) & 3, (d + 1) & 3}) {
      const int t = id(x, y, nd);
      if (dist[t] < 0) {
        dist[t] = static_cast<int16_t>(next_dist);
        queue[tail++] = static_cast<int16_t>(t);
      }
    }
  }
  return std::nullopt;
}

std::string_view PathStatusText(PathStatus status) {
  switch (status) {
    case PathStatus::kFound: return "found";
    case PathStatus::kUnreachable: return "unreachable";
    case PathStatus::kRandomDynamics: return "undefined: the obstacles move at random";
    case PathStatus::kNoSuccess: return "undefined: the task has no success condition";
    case PathStatus::kOverBudget: return "undefined: over the search's state budget";
  }
  return "?";
}

namespace {

inline uint64_t Mix(uint64_t h) {
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  return h;
}

// A world as bytes: a fixed header, then the changed cells in plane order, 3 bytes each (plane index low, high,
// code). Two states have the same world exactly when these bytes are equal.
struct WorldHeader {
  uint8_t carrying, target_x, target_y, unused;
  uint16_t pickable;  // cells that hold a key, ball or box (a function of the rest, kept for the drop rule)
  uint16_t changed;   // number of changed cells that follow
};
static_assert(sizeof(WorldHeader) == 8);
constexpr int kMaxWorldBytes = sizeof(WorldHeader) + 3 * kMaxPlaneBytes;

// Every world met so far, interned: id -> bytes in one arena, bytes -> id through an open-addressing table.
class WorldTable {
 public:
  WorldTable() : slots_(1 << 8, kFree), mask_((1 << 8) - 1) { arena_.reserve(1 << 12); }
  size_t size() const { return offsets_.size(); }
  const uint8_t* Bytes(uint32_t id) const { return arena_.data() + offsets_[id]; }
  static int Length(const uint8_t* w) {
    WorldHeader h;
    std::memcpy(&h, w, sizeof h);
    return static_cast<int>(sizeof h) + 3 * h.changed;
  }
  // The id of these bytes, or kNone where they are not in the table.
  static constexpr uint32_t kNone = ~uint32_t{0};
  uint32_t Find(const uint8_t* w) const {
    const int len = Length(w);
    const uint64_t h = Hash(w, len);
    for (uint64_t i = h & mask_;; i = (i + 1) & mask_) {
      const uint32_t id = slots_[i];
      if (id == kFree) return kNone;
      if (hashes_[id] == h && std::memcmp(Bytes(id), w, static_cast<size_t>(len)) == 0) return id;
    }
  }
  // The id of these bytes; a new world gets the next id (the first one 0).
  uint32_t Intern(const uint8_t* w) {
    const int len = Length(w);
    const uint64_t h = Hash(w, len);
    if (2 * (offsets_.size() + 1) > slots_.size()) Grow();
    for (uint64_t i = h & mask_;; i = (i + 1) & mask_) {
      const uint32_t id = slots_[i];
      if (id == kFree) {
        slots_[i] = static_cast<uint32_t>(offsets_.size());
        offsets_.push_back(arena_.size());
        hashes_.push_back(h);
        arena_.insert(arena_.end(), w, w + len);
        return slots_[i];
      }
      if (hashes_[id] == h && std::memcmp(Bytes(id), w, static_cast<size_t>(len)) == 0) return id;
    }
  }

 private:
  static constexpr uint32_t kFree = ~uint32_t{0};
  // Eight bytes at a time.
  static uint64_t Hash(const uint8_t* w, int len) {
    uint64_t h = static_cast<uint64_t>(len), v;
    int i = 0;
    for (; i + 8 <= len; i += 8) {
      std::memcpy(&v, w + i, 8);
      h = Mix(h ^ v);
    }
    v = 0;
    std::memcpy(&v, w + i, static_cast<size_t>(len - i));
    return Mix(h ^ v);
  }
  void Grow() {
    std::vector<uint32_t> bigger(slots_.size() * 2, kFree);
    bigger.swap(slots_);
    mask_ = slots_.size() - 1;
    for (uint32_t id = 0; id < offsets_.size(); ++id) {
      uint64_t i = hashes_[id] & mask_;
      while (slots_[i] != kFree) i = (i + 1) & mask_;
      slots_[i] = id;
    }
  }
  std::vector<uint8_t> arena_;
  std::vector<size_t> offsets_;
  std::vector<uint64_t> hashes_;
  std::vector<uint32_t> slots_;
  uint64_t mask_;
};

// The pruning rules. Each removes actions (or states) that cannot lie on a shortest path to a rewarded end, so the
// minimum is unchanged; ShortestPathOptions::prune = false turns them all off and the tests compare the two.
// Facts they rest on (engine/tasks/rules/rules.h and the family headers): a step changes at most the front cell, the
// pose, the carried object and the tracked target; no AfterStep reads the agent's direction; an action that
// changes nothing (a no-op) can be cut from any path it does not end, so a shortest path holds no no-op except,
// perhaps, as its rewarded last action. Where a no-op is skipped below, left (always tried) has its outcome.
template <class Rules>
struct Pruning {
  // done changes nothing in MiniGridStep. Only GoToDoor's and GoToObject's AfterStep give it a meaning (their
  // success action); no other AfterStep reads the action done.
  static constexpr bool kTryDone = std::is_same_v<Rules, GoToRules>;
  // Memory's BeforeStep turns pickup into toggle: pickup is toggle there, which is tried.
  static constexpr bool kTryPickup = !std::is_same_v<Rules, MemoryRules>;
  // GoToDoor and GoToObject end the episode unrewarded on every toggle: never on a path.
  static constexpr bool kToggleEver = !std::is_same_v<Rules, GoToRules>;
  // Unlock rewards any toggle after which its door is open, whatever the toggle did (its no-op toggles can be its
  // success): it keeps every toggle (one door, a small search). Elsewhere closing a door never helps: a state whose
  // door is open does at least as well as the same state with it closed. Forward into the closed door is a no-op,
  // drop and pickup fail on either, its own toggle only opens it (the open state is already there), and no other
  // AfterStep prefers a closed door (RedBlueDoors rewards a red door open before the blue one opens); so by
  // induction along any path from the closed state, the open one reaches the same end in no more actions.
  static constexpr bool kToggleAnything = std::is_same_v<Rules, UnlockRules>;
  // PutNear ends the episode on every drop while carrying: drop is its success action and always tried.
  static constexpr bool kDropEnds = std::is_same_v<Rules, PutNearRules>;
  // Whether nothing but forward reads a door's state (not GoToDoor / GoToObject, where every toggle ends the
  // episode, RedBlueDoors, whose reward is the red door's state, or Unlock, whose success is its door's). Then:
  // - Opening a closed door is followed by a forward through it, in one move of two actions. Take any path that
  //   opens a closed door: move that toggle to just before the path's first forward into the door (the agent faces
  //   the door there, and a closed door opens without a key), or drop it where the path never enters the door;
  //   in between the door's state is read by nothing (drop and pickup fail on a door either way; a path that
  //   closes it again loses both toggles). The path is no longer and opens doors only that way.
  // - A state with one more door open than a state of the same pose reached at least two actions earlier is not
  //   queued (the door closed there, open here, all else equal). Any path from here can be followed from there
  //   with one toggle before its first forward into the door, after which both states are the same: from there it
  //   is at most one action longer, so a path through here is longer than one through there, and no shortest path
  //   holds this state. (One action earlier would not do: the path from there could be the one through here.)
  static constexpr bool kDoorsForForwardOnly = !std::is_same_v<Rules, GoToRules> &&
                                               !std::is_same_v<Rules, RedBlueDoorsRules> &&
                                               !std::is_same_v<Rules, UnlockRules>;
  // Whether toggling a box matters only for what it leaves (not GoToDoor / GoToObject, where a toggle ends the
  // episode, Unlock, which rewards toggles, or Memory, whose pickup is a toggle). Then a box that holds something
  // is toggled only as toggle-and-pickup of its content, with empty hands. Take any path that toggles such a box
  // and later picks its content up: move the toggle to just before that pickup (the agent faces the cell then,
  // hands empty). In between, box and content read alike to every action (forward and drop fail on both, a toggle
  // of the content is a no-op, and the content's first pickup is that one), and the tracked target is never inside
  // a box (a target box toggled is gone). A path that never picks the content up loses nothing without the toggle
  // (the content blocks the cell as the box did). An empty box still vanishes by a toggle of its own.
  static constexpr bool kBoxesForContentOnly = !std::is_same_v<Rules, GoToRules> &&
                                               !std::is_same_v<Rules, UnlockRules> &&
                                               !std::is_same_v<Rules, MemoryRules>;
};

template <class Rules>
class Search {
 public:
  Search(const TaskSpec& spec, const TaskLayout& l, const ShortestPathOptions& options)
      : l_(l),
        options_(options),
        poses_(4 * l.width * l.height),
        pose_words_((poses_ + 63) / 64),
        base_(l.cells),
        plane_(l.cells),
        state_(l.state) {
    env_ = CellEnv{plane_.data(), l.stride, l.width, l.height, &x_, &y_, &dir_, &carrying_, &state_,
                   /*step=*/1, static_cast<double>(spec.max_steps > 0 ? spec.max_steps : 1),
                   /*num_obstacles=*/0, 0, 0, 0};
  }

  ShortestPathResult Run() {
    // The start world: nothing changed yet.
    WorldHeader h{};
    h.carrying = l_.carrying;
    if constexpr (Rules::kTracksTarget) {
      h.target_x = l_.state.target_x;
      h.target_y = l_.state.target_y;
    }
    for (int y = 0; y < l_.height; ++y) {
      for (int x = 0; x < l_.width; ++x) h.pickable += kCellTable[l_.At(x, y)].pickup;
    }
    std::memcpy(scratch_.data(), &h, sizeof h);
    current_ = NewOrKnownWorld();
    LoadHeader();
    const Node start{current_, Pose(l_.agent_x, l_.agent_y, l_.agent_dir)};
    Visit(start);
    queue_.push_back(start);
    // Layer `depth` is queue_[begin, end); the two-action moves wait in pending_ for their layer.
    size_t begin = 0, end = 1, previous = 0;
    for (int depth = 0; begin < end || !pending_[0].empty() || !pending_[1].empty() || rewarded_at_ >= 0; ++depth) {
      // The layer before this one is settled: its states are at least two actions before the ones queued now.
      if (kDoors && options_.prune) {
        for (size_t i = previous; i < begin; ++i) Mark(settled_, queue_[i]);
      }
      previous = begin;
      for (size_t i = begin; i < end; ++i) {
        if (const int found = Expand(queue_[i], pending_[depth & 1])) {
          if (found > 0) return {PathStatus::kFound, depth + 1, states_};
          return {PathStatus::kOverBudget, -1, states_};
        }
      }
      // A two-action move begun one layer earlier that ended rewarded: nothing in this layer did sooner.
      if (rewarded_at_ == depth + 1) return {PathStatus::kFound, depth + 1, states_};
      if (rewarded_ && rewarded_at_ < 0) rewarded_at_ = depth + 2;
      // The next layer also holds the two-action moves begun one layer earlier.
      std::vector<Node>& due = pending_[(depth + 1) & 1];
      for (const Node n : due) {
        if (Queue(n)) return {PathStatus::kOverBudget, -1, states_};
      }
      due.clear();
      begin = end;
      end = queue_.size();
    }
    return {PathStatus::kUnreachable, -1, states_};
  }

 private:
  struct Node {
    uint32_t world;
    uint16_t pose;  // (y * width + x) * 4 + dir
  };
  uint16_t Pose(int x, int y, int dir) const { return static_cast<uint16_t>((y * l_.width + x) * 4 + dir); }

  static constexpr bool kDoors = Pruning<Rules>::kDoorsForForwardOnly;
  static constexpr bool kBoxes = Pruning<Rules>::kBoxesForContentOnly;

  // Queues a state met for the first time unless the door rule prunes it; -1 when the budget is spent, else 0.
  int Queue(Node n) {
    if (!Visit(n)) return 0;
    if (states_ > options_.max_states) return -1;
    if (kDoors && options_.prune && Dominated(n)) return 0;
    queue_.push_back(n);
    return 0;
  }

  // Queues the successors of one state (those of a two-action move in later: one layer further on);
  // 1 when one of its actions ends the episode rewarded, -1 when the budget is spent, else 0.
  int Expand(Node node, std::vector<Node>& later) {
    if (node.world != current_) SwitchWorld(node.world);
    const int cell = node.pose >> 2, dir = node.pose & 3;
    const int x = cell % l_.width, y = cell / l_.width;
    const int fx = x + kDirDx[dir], fy = y + kDirDy[dir];
    const bool inside = l_.Inside(fx, fy);
    const int front_index = fy * l_.stride + fx;
    const uint8_t front = inside ? plane_[front_index] : kCellWall;
    for (uint8_t action = 0; action < kNumActions; ++action) {
      if (options_.prune && !Worth(action, front)) continue;
      x_ = static_cast<uint8_t>(x);
      y_ = static_cast<uint8_t>(y);
      dir_ = static_cast<uint8_t>(dir);
      carrying_ = header_.carrying;
      if constexpr (Rules::kTracksTarget) {
        state_.target_x = header_.target_x;
        state_.target_y = header_.target_y;
      }
      const Transition t = RulesStep<Rules>(env_, action);
      const uint8_t new_front = inside ? plane_[front_index] : kCellWall;
      if (inside) plane_[front_index] = front;
      if (t.terminated) {
        if (t.reward > 0) return 1;
        continue;  // lava, a wrong pickup, drop, done or door order: a path ends here unrewarded
      }
      // The target toggled away (a target box opened) can never be carried again: no success from here.
      if (Rules::kTracksTarget && options_.prune && state_.target_x == kTargetGone) continue;
      uint8_t last_front = new_front;
      const int second = options_.prune ? SecondAction(action, front, new_front) : -1;
      if (second >= 0) {
        // The rest of a two-action move, by the step as well, from the state the first action left.
        plane_[front_index] = new_front;
        const Transition t2 = RulesStep<Rules>(env_, static_cast<uint8_t>(second));
        last_front = plane_[front_index];
        plane_[front_index] = front;
        if (t2.terminated) {
          rewarded_ |= t2.reward > 0;  // found one layer further on (Run)
          continue;
        }
      }
      Node next{current_, Pose(x_, y_, dir_)};
      const bool target_moved =
          Rules::kTracksTarget && (state_.target_x != header_.target_x || state_.target_y != header_.target_y);
      if (last_front != front || carrying_ != header_.carrying || target_moved) {
        next.world = Derive(front_index, front, last_front);
      }
      if (second >= 0) {
        later.push_back(next);
      } else if (Queue(next)) {
        return -1;
      }
    }
    return 0;
  }

  // The action that completes a two-action move begun by `action` (front: the front cell before it, now: after
  // it), or -1: forward through a door it opened, pickup of what a box it toggled held (Pruning says why).
  int SecondAction(uint8_t action, uint8_t front, uint8_t now) const {
    if (action != kToggle || now == front) return -1;
    if (kDoors && IsDoorCell(front) && DoorState(front) == kDoorClosed) return kForward;
    if (kBoxes && IsBoxCell(front) && BoxContent(front) != kCellEmpty) return kPickup;
    return -1;
  }

  // Whether action can lie on a shortest path from the current state (the rules of Pruning, and these):
  bool Worth(uint8_t action, uint8_t front) const {
    using P = Pruning<Rules>;
    const uint8_t held = header_.carrying;
    switch (action) {
      case kPickup:
        // A pickup that fails (nothing pickable in front, or the hands full) is a no-op, except where the pickup
        // rules reward a pickup while the target is in hand (PutNear ends a failed pickup unrewarded, which no path
        // needs).
        if (!P::kTryPickup) return false;
        if (kCellTable[front].pickup && held == kCellEmpty) return true;
        if constexpr (Rules::kTracksTarget) return header_.target_x == kTargetCarried;
        return false;
      case kDrop:
        // With empty hands, or onto a cell that is not empty, drop is a no-op (PutNear ends a failed drop while
        // carrying, unrewarded).
        if (held == kCellEmpty || front != kCellEmpty) return false;
        if (P::kDropEnds) return true;
        // A drop is useful only to free the hands for another object. Where no other object can ever be picked up
        // (no key, ball or box in the grid, and the carried object is not a box that could be toggled into its
        // content on the floor), take any path with a drop: until the object is picked up again (it is the only
        // thing to pick up), the path makes no use of the object's cell (forward into it, toggle on it and the
        // re-pickup's alternatives are no-ops) nor of empty hands (pickups find nothing; a locked door only needs
        // the key in hand); so the same path without the drop, and without the re-pickup or, where that pickup was
        // the rewarded last action, with it (the pickup rules reward a pickup while the target is in hand), ends
        // the same way in fewer actions.
        return header_.pickable > 0 || (IsBoxCell(held) && BoxContent(held) != kCellEmpty);
      case kToggle:
        if (P::kToggleAnything) return true;
        if (!P::kToggleEver) return false;
        // Toggle changes only a box, a closed door, or a locked door with its key in hand: elsewhere it is a no-op.
        // Toggling an open door closes it (Pruning::kToggleAnything says why that never helps). A box that holds
        // something is opened only with empty hands (Pruning::kBoxesForContentOnly).
        if (IsBoxCell(front)) return !kBoxes || BoxContent(front) == kCellEmpty || held == kCellEmpty;
        if (!IsDoorCell(front)) return false;
        if (DoorState(front) == kDoorClosed) return true;
        return DoorState(front) == kDoorLocked && IsKeyCell(held) && CellColor(held) == CellColor(front);
      case kDone: return P::kTryDone;
      default: return true;
    }
  }

  // The current world with the cell at plane index `index` now `code` (it was `old`), and the hands and the target
  // as the step left them in carrying_ and state_.
  uint32_t Derive(int index, uint8_t old, uint8_t code) {
    WorldHeader h = header_;
    h.carrying = carrying_;
    if constexpr (Rules::kTracksTarget) {
      h.target_x = state_.target_x;
      h.target_y = state_.target_y;
    }
    h.pickable = static_cast<uint16_t>(h.pickable - kCellTable[old].pickup + kCellTable[code].pickup);
    const uint8_t* from = worlds_.Bytes(current_) + sizeof(WorldHeader);
    uint8_t* to = scratch_.data() + sizeof(WorldHeader);
    auto put = [&to](int at, uint8_t c) {
      to[0] = static_cast<uint8_t>(at);
      to[1] = static_cast<uint8_t>(at >> 8);
      to[2] = c;
      to += 3;
    };
    bool written = old == code;          // an unchanged cell keeps its entry, or its lack of one
    const bool back = code == base_[index];  // back to the start layout's code: no entry
    for (int i = 0; i < header_.changed; ++i, from += 3) {
      const int at = from[0] | from[1] << 8;
      if (!written && at >= index) {
        written = true;
        if (!back) put(index, code);
        if (at == index) continue;  // replaced
      }
      put(at, from[2]);
    }
    if (!written && !back) put(index, code);
    h.changed = static_cast<uint16_t>((to - scratch_.data() - sizeof(WorldHeader)) / 3);
    std::memcpy(scratch_.data(), &h, sizeof h);
    return NewOrKnownWorld();
  }

  // The id of the world in scratch_; a new one gets its empty bitmaps of poses and its dominating worlds.
  uint32_t NewOrKnownWorld() {
    const size_t known = worlds_.size();
    const uint32_t id = worlds_.Intern(scratch_.data());
    if (worlds_.size() == known) return id;
    visited_.resize(worlds_.size() * pose_words_, 0);
    if (kDoors && options_.prune) {
      settled_.resize(worlds_.size() * pose_words_, 0);
      FindDominators();
    }
    return id;
  }

  // The worlds already met that equal the one in scratch_ but for one of its open doors, closed there
  // (Pruning::kDoorsForForwardOnly): appended to dominators_, the new world's range ending at dominator_end_.back().
  void FindDominators() {
    WorldHeader h;
    std::memcpy(&h, scratch_.data(), sizeof h);
    uint8_t* entries = scratch_.data() + sizeof h;
    for (int i = 0; i < h.changed; ++i) {
      uint8_t* e = entries + 3 * i;
      const uint8_t code = e[2];
      if (!IsDoorCell(code) || DoorState(code) != kDoorOpen) continue;
      const int at = e[0] | e[1] << 8;
      const uint8_t closed = DoorCell(CellColor(code), kDoorClosed);
      uint32_t w = WorldTable::kNone;
      if (base_[at] == closed) {  // closed is the start's code: the entry goes
        std::memcpy(other_.data(), scratch_.data(), sizeof h + 3 * i);
        std::memcpy(other_.data() + sizeof h + 3 * i, e + 3, 3 * (h.changed - i - 1));
        WorldHeader o = h;
        o.changed = static_cast<uint16_t>(h.changed - 1);
        std::memcpy(other_.data(), &o, sizeof o);
        w = worlds_.Find(other_.data());
      } else {
        e[2] = closed;
        w = worlds_.Find(scratch_.data());
        e[2] = code;
      }
      if (w != WorldTable::kNone) dominators_.push_back(w);
    }
    dominator_end_.push_back(static_cast<uint32_t>(dominators_.size()));
  }

  // Whether a settled state of a dominating world has this pose.
  bool Dominated(Node n) const {
    const uint32_t begin = n.world == 0 ? 0 : dominator_end_[n.world - 1];
    for (uint32_t i = begin; i < dominator_end_[n.world]; ++i) {
      if (Has(settled_, Node{dominators_[i], n.pose})) return true;
    }
    return false;
  }

  // Marks a state visited; true when it was not.
  bool Visit(Node n) {
    if (Has(visited_, n)) return false;
    Mark(visited_, n);
    ++states_;
    return true;
  }
  bool Has(const std::vector<uint64_t>& bits, Node n) const {
    return (bits[static_cast<size_t>(n.world) * pose_words_ + (n.pose >> 6)] >> (n.pose & 63)) & 1;
  }
  void Mark(std::vector<uint64_t>& bits, Node n) const {
    bits[static_cast<size_t>(n.world) * pose_words_ + (n.pose >> 6)] |= uint64_t{1} << (n.pose & 63);
  }

  // Puts the world's cells on the scratch plane (the current world's taken off first) and its header in header_.
  void SwitchWorld(uint32_t world) {
    const uint8_t* cur = worlds_.Bytes(current_) + sizeof(WorldHeader);
    for (int i = 0; i < header_.changed; ++i, cur += 3) {
      const int at = cur[0] | cur[1] << 8;
      plane_[at] = base_[at];
    }
    current_ = world;
    LoadHeader();
    const uint8_t* next = worlds_.Bytes(current_) + sizeof(WorldHeader);
    for (int i = 0; i < header_.changed; ++i, next += 3) plane_[next[0] | next[1] << 8] = next[2];
  }
  void LoadHeader() { std::memcpy(&header_, worlds_.Bytes(current_), sizeof header_); }

  const TaskLayout& l_;
  const ShortestPathOptions options_;
  const int poses_, pose_words_;
  const decltype(TaskLayout::cells) base_;
  decltype(TaskLayout::cells) plane_;  // the current world's cells
  // The env the step sees: the scratch plane and these.
  uint8_t x_ = 0, y_ = 0, dir_ = 0, carrying_ = kCellEmpty;
  TaskState state_;
  CellEnv env_;
  WorldTable worlds_;
  uint32_t current_ = 0;
  WorldHeader header_{};
  std::array<uint8_t, kMaxWorldBytes> scratch_{};
  std::vector<uint64_t> visited_;  // per world, pose_words_ words: bit pose set once the state is met
  std::vector<uint64_t> settled_;  // the same for the states of the layers being expanded and before
  std::vector<uint32_t> dominators_, dominator_end_;  // per world (Pruning::kDoorsForForwardOnly)
  std::array<std::vector<Node>, 2> pending_;  // two-action moves, by the parity of the layer they join
  bool rewarded_ = false;  // a two-action move ended rewarded in the layer being expanded
  int rewarded_at_ = -1;   // the depth that gives
  std::array<uint8_t, kMaxWorldBytes> other_{};
  int64_t states_ = 0;
  std::vector<Node> queue_;
};

}  // namespace

ShortestPathResult ShortestPath(Task task, const TaskLayout& layout, const ShortestPathOptions& options) {
  const TaskSpec& spec = Spec(task);
  switch (spec.family) {
    case Family::kRobotToExit:
      throw std::invalid_argument("ShortestPath(task, layout) is for the Minigrid tasks; RobotToExit takes a Layout");
    case Family::kDynamicObstacles: return {PathStatus::kRandomDynamics, -1, 0};
    case Family::kPlayground: return {PathStatus::kNoSuccess, -1, 0};
    default: break;
  }
  ShortestPathResult result;
  DispatchRules(spec.family, [&](auto rules) {
    using Rules = decltype(rules);
    if constexpr (!std::is_same_v<Rules, DynamicObstaclesRules>) {
      // On the heap: the scratch plane, the start layout and a world's bytes are a few KB.
      result = std::make_unique<Search<Rules>>(spec, layout, options)->Run();
    }
  });
  return result;
}

}  // namespace gridppo::engine
