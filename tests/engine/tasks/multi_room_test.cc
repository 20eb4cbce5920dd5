// MultiRoom's generator: for each id, 20,000 (chain, layout) pairs -> the chain's rooms are closed wall rims inside
// the grid, joined in order by closed doors of a colour other than the previous door's, with nothing else in the
// grid but the goal in the last room (the agent in the first); the outer loop never reaches its bound; and the
// distributions of the attempts, the first room's corner, every room's size, every exit door's wall and offset and
// the agent-goal distance match histograms measured from Minigrid itself (a two-sample test), while the door
// colours, the agent's direction and the cells of the agent and the goal in their rooms match exact shares.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "engine/task_layout.h"
#include "engine/tasks/layouts/draws.h"
#include "engine/tasks/layouts/multi_room_chain.h"

namespace gridppo::engine::multi_room_test {

constexpr int kDraws = 20000;
constexpr uint64_t kSeed = 12345, kEpisode = 3;

using Histogram = std::map<int, int>;  // value -> count
using Histograms = std::map<std::string, Histogram>;

struct Reference {
  std::string_view id;
  int seeds;  // layouts behind each histogram
  Histograms hists;
};

// Minigrid 2.3.1's own layouts, env.reset(seed=s) for s in range(200000): the outer loop's attempts (top-level
// _placeRoom calls), room 0's corner, each room k's size (sxk, syk), the wall (0 right, 1 south, 2 left, 3 north)
// and offset from the room's corner of each room k's exit door (wallk, offk), and the Manhattan distance from the
// agent to the goal (dist). Recompute with (ID one of the three, printing these initialisers):
//   PYTHONPATH=<minigrid 2.3.1 and gymnasium 0.29.1> python3 -c '
//   import sys, collections, gymnasium as gym, minigrid; from minigrid.envs.multiroom import MultiRoomEnv as M
//   minigrid.register_minigrid_envs(); place, tries = M._placeRoom, []
//   M._placeRoom = lambda s, k, roomList, **kw: (tries.append(not roomList), place(s, k, roomList, **kw))[1]
//   e, h = gym.make(sys.argv[1]).unwrapped, collections.defaultdict(collections.Counter)
//   for seed in range(int(sys.argv[2])):
//     tries.clear(); e.reset(seed=seed); r = e.rooms; h["attempts"][sum(tries)] += 1
//     h["top0x"][r[0].top[0]] += 1; h["top0y"][r[0].top[1]] += 1
//     h["dist"][abs(int(e.agent_pos[0]) - e.goal_pos[0]) + abs(int(e.agent_pos[1]) - e.goal_pos[1])] += 1
//     for k, (a, b) in enumerate(zip(r, r[1:])):
//       (x, y), (w, t), (dx, dy) = a.top, a.size, b.entryDoorPos
//       h[f"sx{k}"][w] += 1; h[f"sy{k}"][t] += 1
//       wall = 0 if dx == x + w - 1 else 1 if dy == y + t - 1 else 2 if dx == x else 3
//       h[f"wall{k}"][wall] += 1; h[f"off{k}"][dy - y if wall % 2 == 0 else dx - x] += 1
//     h[f"sx{len(r) - 1}"][r[-1].size[0]] += 1; h[f"sy{len(r) - 1}"][r[-1].size[1]] += 1
//   for n, c in h.items(): print("{\"%s\", {%s}}," % (n, ", ".join(map("{%d, %d}".__mod__, sorted(c.items())))))
//   ' MiniGrid-MultiRoom-ID-v0 200000

const Reference kN2S4 = {"MiniGrid-MultiRoom-N2-S4-v0", 200000, {
    {"attempts", {{1, 174415}, {2, 22157}, {3, 3006}, {4, 370}, {5, 47}, {6, 5}}},
    {"top0x", {{0, 8944}, {1, 9099}, {2, 9121}, {3, 9123}, {4, 9062}, {5, 9012}, {6, 9192}, {7, 8933}, {8, 9231},
               {9, 9195}, {10, 9115}, {11, 9182}, {12, 9121}, {13, 9257}, {14, 9018}, {15, 9244}, {16, 9040},
               {17, 9037}, {18, 9254}, {19, 8983}, {20, 9043}, {21, 8794}}},
    {"top0y", {{0, 9452}, {1, 9486}, {2, 9438}, {3, 9480}, {4, 9492}, {5, 9629}, {6, 9571}, {7, 9469}, {8, 9679},
               {9, 9603}, {10, 9605}, {11, 9432}, {12, 9545}, {13, 9526}, {14, 9576}, {15, 9513}, {16, 9608},
               {17, 9381}, {18, 9445}, {19, 9529}, {20, 9541}}},
    {"dist", {{2, 18981}, {3, 62905}, {4, 75017}, {5, 36970}, {6, 6127}}},
    {"sx0", {{4, 200000}}},
    {"sy0", {{4, 200000}}},
    {"wall0", {{0, 65498}, {1, 67117}, {3, 67385}}},
    {"off0", {{1, 100502}, {2, 99498}}},
    {"sx1", {{4, 200000}}},
    {"sy1", {{4, 200000}}},
}};

const Reference kN4S5 = {"MiniGrid-MultiRoom-N4-S5-v0", 200000, {
    {"attempts", {{1, 100988}, {2, 49954}, {3, 24649}, {4, 12440}, {5, 5960}, {6, 2961}, {7, 1558}, {8, 745},
                  {9, 370}, {10, 198}, {11, 89}, {12, 44}, {13, 20}, {14, 11}, {15, 7}, {16, 2}, {17, 2}, {18, 2}}},
    {"top0x", {{0, 11817}, {1, 11535}, {2, 11469}, {3, 11097}, {4, 10836}, {5, 10661}, {6, 10540}, {7, 10285},
               {8, 9937}, {9, 9708}, {10, 9281}, {11, 9124}, {12, 8902}, {13, 8290}, {14, 7925}, {15, 7877},
               {16, 7191}, {17, 6438}, {18, 7104}, {19, 8016}, {20, 8139}, {21, 3828}}},
    {"top0y", {{0, 13198}, {1, 12996}, {2, 12700}, {3, 10235}, {4, 8974}, {5, 9135}, {6, 9193}, {7, 8815}, {8, 8567},
               {9, 8706}, {10, 8601}, {11, 8337}, {12, 8102}, {13, 8331}, {14, 8349}, {15, 8299}, {16, 8274},
               {17, 9891}, {18, 11453}, {19, 11838}, {20, 6006}}},
    {"dist", {{3, 71}, {4, 337}, {5, 923}, {6, 1593}, {7, 2238}, {8, 3029}, {9, 3953}, {10, 5648}, {11, 7498},
              {12, 9291}, {13, 10993}, {14, 11904}, {15, 13810}, {16, 16938}, {17, 21034}, {18, 23212}, {19, 22403},
              {20, 18362}, {21, 12695}, {22, 7542}, {23, 3933}, {24, 1681}, {25, 674}, {26, 181}, {27, 45}, {28, 9},
              {29, 3}}},
    {"sx0", {{4, 103806}, {5, 96194}}},
    {"sy0", {{4, 103704}, {5, 96296}}},
    {"wall0", {{0, 69185}, {1, 73394}, {3, 57421}}},
    {"off0", {{1, 82220}, {2, 84803}, {3, 32977}}},
    {"sx1", {{4, 101561}, {5, 98439}}},
    {"sy1", {{4, 101658}, {5, 98342}}},
    {"wall1", {{0, 69252}, {1, 59603}, {2, 19589}, {3, 51556}}},
    {"off1", {{1, 69020}, {2, 90314}, {3, 40666}}},
    {"sx2", {{4, 103248}, {5, 96752}}},
    {"sy2", {{4, 103980}, {5, 96020}}},
    {"wall2", {{0, 66341}, {1, 56232}, {2, 29949}, {3, 47478}}},
    {"off2", {{1, 72700}, {2, 89084}, {3, 38216}}},
    {"sx3", {{4, 103322}, {5, 96678}}},
    {"sy3", {{4, 104198}, {5, 95802}}},
    {"wall3", {{0, 60003}, {1, 55263}, {2, 37645}, {3, 47089}}},
    {"off3", {{1, 73491}, {2, 88849}, {3, 37660}}},
    {"sx4", {{4, 103611}, {5, 96389}}},
    {"sy4", {{4, 103665}, {5, 96335}}},
    {"wall4", {{0, 54029}, {1, 53595}, {2, 44163}, {3, 48213}}},
    {"off4", {{1, 74640}, {2, 88852}, {3, 36508}}},
    {"sx5", {{4, 107342}, {5, 92658}}},
    {"sy5", {{4, 107861}, {5, 92139}}},
}};

const Reference kN6 = {"MiniGrid-MultiRoom-N6-v0", 200000, {
    {"attempts", {{1, 43737}, {2, 33989}, {3, 26743}, {4, 20856}, {5, 16350}, {6, 12624}, {7, 10023}, {8, 7857},
                  {9, 6125}, {10, 4676}, {11, 3781}, {12, 2875}, {13, 2218}, {14, 1806}, {15, 1413}, {16, 1053},
                  {17, 841}, {18, 664}, {19, 480}, {20, 419}, {21, 309}, {22, 274}, {23, 216}, {24, 166}, {25, 108},
                  {26, 89}, {27, 60}, {28, 57}, {29, 34}, {30, 37}, {31, 39}, {32, 22}, {33, 9}, {34, 15}, {35, 9},
                  {36, 5}, {37, 2}, {38, 10}, {39, 2}, {40, 2}, {41, 1}, {42, 1}, {43, 2}, {44, 1}}},
    {"top0x", {{0, 15700}, {1, 15065}, {2, 13927}, {3, 12840}, {4, 11718}, {5, 10743}, {6, 9755}, {7, 8827},
               {8, 8255}, {9, 7872}, {10, 7621}, {11, 7673}, {12, 7838}, {13, 8540}, {14, 8867}, {15, 9743},
               {16, 9042}, {17, 8054}, {18, 6896}, {19, 5563}, {20, 3759}, {21, 1702}}},
    {"top0y", {{0, 15301}, {1, 14381}, {2, 13456}, {3, 12129}, {4, 10929}, {5, 10398}, {6, 9553}, {7, 9245},
               {8, 9318}, {9, 9146}, {10, 9148}, {11, 9191}, {12, 9441}, {13, 9952}, {14, 10383}, {15, 9599},
               {16, 8533}, {17, 7478}, {18, 5949}, {19, 4183}, {20, 2287}}},
    {"dist", {{3, 35}, {4, 176}, {5, 544}, {6, 1161}, {7, 2076}, {8, 3235}, {9, 4477}, {10, 5857}, {11, 7172},
              {12, 8272}, {13, 9739}, {14, 10702}, {15, 11640}, {16, 12152}, {17, 12580}, {18, 12082}, {19, 11956},
              {20, 11518}, {21, 10467}, {22, 9851}, {23, 8837}, {24, 7994}, {25, 6999}, {26, 6234}, {27, 5509},
              {28, 4564}, {29, 3703}, {30, 3044}, {31, 2344}, {32, 1803}, {33, 1308}, {34, 829}, {35, 498}, {36, 318},
              {37, 178}, {38, 82}, {39, 48}, {40, 12}, {41, 4}}},
    {"sx0", {{4, 38361}, {5, 34819}, {6, 31364}, {7, 28199}, {8, 25106}, {9, 22370}, {10, 19781}}},
    {"sy0", {{4, 38239}, {5, 34659}, {6, 31269}, {7, 28232}, {8, 25228}, {9, 22600}, {10, 19773}}},
    {"wall0", {{0, 62833}, {1, 71258}, {3, 65909}}},
    {"off0", {{1, 52705}, {2, 53689}, {3, 35469}, {4, 24177}, {5, 15890}, {6, 10055}, {7, 5641}, {8, 2374}}},
    {"sx1", {{4, 35825}, {5, 33460}, {6, 31564}, {7, 28969}, {8, 26120}, {9, 23314}, {10, 20748}}},
    {"sy1", {{4, 35947}, {5, 33714}, {6, 31568}, {7, 28582}, {8, 26121}, {9, 23254}, {10, 20814}}},
    {"wall1", {{0, 63630}, {1, 51093}, {2, 40077}, {3, 45200}}},
    {"off1", {{1, 45750}, {2, 52660}, {3, 38008}, {4, 26356}, {5, 17485}, {6, 10988}, {7, 6122}, {8, 2631}}},
    {"sx2", {{4, 36410}, {5, 33751}, {6, 31223}, {7, 28508}, {8, 25680}, {9, 23560}, {10, 20868}}},
    {"sy2", {{4, 40152}, {5, 35662}, {6, 31720}, {7, 28173}, {8, 24606}, {9, 21235}, {10, 18452}}},
    {"wall2", {{0, 54621}, {1, 47771}, {2, 58877}, {3, 38731}}},
    {"off2", {{1, 49049}, {2, 53872}, {3, 37375}, {4, 25326}, {5, 16670}, {6, 10070}, {7, 5427}, {8, 2211}}},
    {"sx3", {{4, 38198}, {5, 34718}, {6, 31186}, {7, 28319}, {8, 25318}, {9, 22384}, {10, 19877}}},
    {"sy3", {{4, 40086}, {5, 35889}, {6, 31719}, {7, 28022}, {8, 24475}, {9, 21321}, {10, 18488}}},
    {"wall3", {{0, 39553}, {1, 53634}, {2, 61447}, {3, 45366}}},
    {"off3", {{1, 50896}, {2, 55009}, {3, 36943}, {4, 24634}, {5, 15887}, {6, 9458}, {7, 5102}, {8, 2071}}},
    {"sx4", {{4, 40554}, {5, 36180}, {6, 32481}, {7, 28038}, {8, 24457}, {9, 20758}, {10, 17532}}},
    {"sy4", {{4, 39279}, {5, 35251}, {6, 31873}, {7, 28282}, {8, 24688}, {9, 21616}, {10, 19011}}},
    {"wall4", {{0, 34339}, {1, 54469}, {2, 59841}, {3, 51351}}},
    {"off4", {{1, 51631}, {2, 56189}, {3, 37804}, {4, 24384}, {5, 15084}, {6, 8750}, {7, 4403}, {8, 1755}}},
    {"sx5", {{4, 48534}, {5, 39554}, {6, 32510}, {7, 26396}, {8, 21276}, {9, 17388}, {10, 14342}}},
    {"sy5", {{4, 47412}, {5, 38561}, {6, 31857}, {7, 26309}, {8, 21814}, {9, 18576}, {10, 15471}}},
}};

// The reference's shares are estimates too: compare the two samples. Adjacent values are pooled until a group holds
// at least 0.25% of both samples together (the normal approximation needs counts of tens), then each group's two
// shares must agree within 5 standard deviations of their difference (pooled binomial variance, both sizes).
void ExpectSameHistogram(const std::string& what, const Histogram& ours, int n1, const Histogram& ref, int n2) {
  std::vector<int> keys;
  for (const auto& [k, c] : ours) keys.push_back(k);
  for (const auto& [k, c] : ref) keys.push_back(k);
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  const auto at = [](const Histogram& h, int k) {
    const auto it = h.find(k);
    return it == h.end() ? 0 : it->second;
  };
  // groups: [first key, counts ours, counts ref]
  std::vector<std::array<long, 3>> groups;
  const double min_pooled = 0.0025 * (n1 + n2);
  for (int k : keys) {
    if (groups.empty() || groups.back()[1] + groups.back()[2] >= min_pooled) groups.push_back({k, 0, 0});
    groups.back()[1] += at(ours, k);
    groups.back()[2] += at(ref, k);
  }
  if (groups.size() > 1 && groups.back()[1] + groups.back()[2] < min_pooled) {
    groups[groups.size() - 2][1] += groups.back()[1];
    groups[groups.size() - 2][2] += groups.back()[2];
    groups.pop_back();
  }
  for (const auto& [first, c1, c2] : groups) {
    const double p = static_cast<double>(c1 + c2) / (n1 + n2);
    const double sd = std::sqrt(p * (1 - p) * (1.0 / n1 + 1.0 / n2));
    EXPECT_LE(std::abs(static_cast<double>(c1) / n1 - static_cast<double>(c2) / n2), 5 * sd + 1e-12)
        << what << " from " << first << ": " << c1 << " of " << n1 << " vs Minigrid's " << c2 << " of " << n2;
  }
}

// |count - n p| within 5 binomial standard deviations.
void ExpectShare(int count, int n, double p, const std::string& what) {
  const double sd = std::sqrt(n * p * (1 - p));
  EXPECT_LE(std::abs(count - n * p), 5 * sd + 1e-9) << what << ": " << count << " of " << n << ", expected share " << p;
}

// A sum of independent Bernoulli(p_i) (sum_p = sum of p_i, var = sum of p_i (1 - p_i)) within 5 standard deviations.
void ExpectBernoulliSum(int count, double sum_p, double var, const std::string& what) {
  EXPECT_LE(std::abs(count - sum_p), 5 * std::sqrt(var) + 1e-9) << what << ": " << count << ", expected " << sum_p;
}

bool InRect(const MultiRoomRoom& r, int x, int y) {
  return x >= r.top_x && x < r.top_x + r.size_x && y >= r.top_y && y < r.top_y + r.size_y;
}
bool InInterior(const MultiRoomRoom& r, int x, int y) {
  return x > r.top_x && x < r.top_x + r.size_x - 1 && y > r.top_y && y < r.top_y + r.size_y - 1;
}
bool OnRimNotCorner(const MultiRoomRoom& r, int x, int y) {
  const int x1 = r.top_x + r.size_x - 1, y1 = r.top_y + r.size_y - 1;
  const bool side_x = (x == r.top_x || x == x1) && y > r.top_y && y < y1;
  const bool side_y = (y == r.top_y || y == y1) && x > r.top_x && x < x1;
  return side_x || side_y;
}

// Steps from the agent to the goal through every cell but walls (closed doors open with one toggle).
int CellDistance(const TaskLayout& l, int gx, int gy) {
  std::array<int, kMaxGridCells> dist;
  dist.fill(-1);
  std::array<int, kMaxGridCells> queue;
  int head = 0, tail = 0;
  dist[l.agent_y * l.width + l.agent_x] = 0;
  queue[tail++] = l.agent_y * l.width + l.agent_x;
  while (head < tail) {
    const int c = queue[head++], x = c % l.width, y = c / l.width;
    if (x == gx && y == gy) return dist[c];
    const int dx[4] = {1, 0, -1, 0}, dy[4] = {0, 1, 0, -1};
    for (int k = 0; k < 4; ++k) {
      const int nx = x + dx[k], ny = y + dy[k];
      if (!l.Inside(nx, ny) || l.At(nx, ny) == kCellWall || dist[ny * l.width + nx] >= 0) continue;
      dist[ny * l.width + nx] = dist[c] + 1;
      queue[tail++] = ny * l.width + nx;
    }
  }
  return -1;
}

void CheckId(const Reference& ref) {
  SCOPED_TRACE(std::string(ref.id));
  const Task task = *TaskFromName(ref.id);
  const TaskSpec& spec = Spec(task);
  const TaskParams& p = spec.params;
  Histograms ours;
  int door_color[kMultiRoomMaxRooms][kNumColors] = {}, same_as_two_back = 0, doors_two_back = 0, dirs[4] = {};
  int agent_first_column = 0, goal_first_row = 0, max_attempts = 0;
  double agent_p = 0, agent_var = 0, goal_p = 0, goal_var = 0, attempts_sum = 0;
  for (int i = 0; i < kDraws; ++i) {
    Draws d(kSeed, static_cast<uint64_t>(i), kEpisode);
    const MultiRoomChain chain = DrawMultiRoomChain(spec, d);
    const TaskLayout l = GenerateTaskLayout(task, kSeed, static_cast<uint64_t>(i), kEpisode);
    const int n = chain.num_rooms;
    ASSERT_TRUE(chain.wanted >= p.min_rooms && chain.wanted <= p.max_rooms);
    ASSERT_EQ(n, chain.wanted);
    ASSERT_LT(chain.attempts, kMultiRoomMaxAttempts);
    max_attempts = std::max(max_attempts, chain.attempts);
    attempts_sum += chain.attempts;
    // Rooms: inside the grid (Minigrid keeps the last row free), sizes in range, interiors disjoint.
    std::array<int, kMaxGridCells> interior_of{};
    for (int k = 0; k < n; ++k) {
      const MultiRoomRoom& r = chain.rooms[k];
      ASSERT_TRUE(r.size_x >= 4 && r.size_x <= p.max_room_size && r.size_y >= 4 && r.size_y <= p.max_room_size);
      ASSERT_TRUE(r.top_x >= 0 && r.top_y >= 0 && r.top_x + r.size_x <= 25 && r.top_y + r.size_y <= 24);
      for (int y = r.top_y + 1; y < r.top_y + r.size_y - 1; ++y)
        for (int x = r.top_x + 1; x < r.top_x + r.size_x - 1; ++x) ASSERT_EQ(interior_of[y * 25 + x]++, 0);
      if (k > 0) {
        // The entry door sits on the parent's rim and on its own, off the corners.
        ASSERT_TRUE(OnRimNotCorner(chain.rooms[k - 1], r.entry_x, r.entry_y));
        ASSERT_TRUE(OnRimNotCorner(r, r.entry_x, r.entry_y));
      }
    }
    // The grid: room rims are walls but for the entry doors; the goal in the last room's interior; nothing else.
    int goals = 0, doors = 0, gx = -1, gy = -1;
    for (int y = 0; y < 25; ++y) {
      for (int x = 0; x < 25; ++x) {
        const uint8_t c = l.At(x, y);
        int door_of = -1;
        bool on_rim = false;
        for (int k = 0; k < n; ++k) {
          const MultiRoomRoom& r = chain.rooms[k];
          on_rim |= InRect(r, x, y) && !InInterior(r, x, y);
          if (k > 0 && r.entry_x == x && r.entry_y == y) door_of = k;
        }
        if (door_of > 0) {
          ASSERT_TRUE(IsDoorCell(c) && DoorState(c) == kDoorClosed) << x << "," << y;
          ++doors;
        } else if (on_rim) {
          ASSERT_EQ(c, kCellWall) << x << "," << y;
        } else if (c == kCellGoal) {
          ASSERT_TRUE(InInterior(chain.rooms[n - 1], x, y));
          ++goals, gx = x, gy = y;
        } else {
          ASSERT_EQ(c, kCellEmpty) << x << "," << y;
        }
      }
    }
    ASSERT_EQ(doors, n - 1);
    ASSERT_EQ(goals, 1);
    const MultiRoomRoom& first = chain.rooms[0];
    const MultiRoomRoom& last = chain.rooms[n - 1];
    ASSERT_TRUE(InInterior(first, l.agent_x, l.agent_y));
    ASSERT_GT(CellDistance(l, gx, gy), 0);
    ASSERT_EQ(l.state, TaskState{});
    // Door colours: each differs from the previous door's.
    int prev = -1, two_back = -1;
    for (int k = 1; k < n; ++k) {
      const int color = CellColor(l.At(chain.rooms[k].entry_x, chain.rooms[k].entry_y));
      ASSERT_NE(color, prev);
      ++door_color[k][color];
      if (two_back >= 0) same_as_two_back += color == two_back, ++doors_two_back;
      two_back = prev;
      prev = color;
    }
    ++dirs[l.agent_dir];
    // place_agent / place_obj: uniform over the room's interior, so the first interior column (row) with
    // probability 1 / (interior width (height)).
    const double pa = 1.0 / (first.size_x - 2), pg = 1.0 / (last.size_y - 2);
    agent_first_column += l.agent_x == first.top_x + 1;
    agent_p += pa, agent_var += pa * (1 - pa);
    goal_first_row += gy == last.top_y + 1;
    goal_p += pg, goal_var += pg * (1 - pg);
    // The histograms the reference holds.
    ++ours["attempts"][chain.attempts];
    ++ours["top0x"][first.top_x];
    ++ours["top0y"][first.top_y];
    ++ours["dist"][std::abs(l.agent_x - gx) + std::abs(l.agent_y - gy)];
    for (int k = 0; k < n; ++k) {
      const MultiRoomRoom& r = chain.rooms[k];
      ++ours["sx" + std::to_string(k)][r.size_x];
      ++ours["sy" + std::to_string(k)][r.size_y];
      if (k + 1 == n) continue;
      const int dx = chain.rooms[k + 1].entry_x, dy = chain.rooms[k + 1].entry_y;
      const int wall = dx == r.top_x + r.size_x - 1 ? 0 : dy == r.top_y + r.size_y - 1 ? 1 : dx == r.top_x ? 2 : 3;
      ++ours["wall" + std::to_string(k)][wall];
      ++ours["off" + std::to_string(k)][wall % 2 == 0 ? dy - r.top_y : dx - r.top_x];
    }
  }
  ::testing::Test::RecordProperty("attempts_max", max_attempts);
  ::testing::Test::RecordProperty("attempts_mean", std::to_string(attempts_sum / kDraws));
  for (const auto& [name, hist] : ref.hists) {
    ASSERT_TRUE(ours.contains(name)) << name;
    ExpectSameHistogram(name, ours[name], kDraws, hist, ref.seeds);
  }
  EXPECT_EQ(ours.size(), ref.hists.size());
  // The first door draws from all six colours, each later one from the five but the previous: every door's colour
  // is uniform, and a door repeats the one two back with probability 1/5.
  for (int k = 1; k < p.max_rooms; ++k)
    for (int c = 0; c < kNumColors; ++c) ExpectShare(door_color[k][c], kDraws, 1.0 / 6, "door " + std::to_string(k));
  if (doors_two_back > 0) ExpectShare(same_as_two_back, doors_two_back, 0.2, "door colour as two doors back");
  for (int k = 0; k < 4; ++k) ExpectShare(dirs[k], kDraws, 0.25, "agent direction");
  ExpectBernoulliSum(agent_first_column, agent_p, agent_var, "agent in room 0's first interior column");
  ExpectBernoulliSum(goal_first_row, goal_p, goal_var, "goal in the last room's first interior row");
}

TEST(MultiRoomLayout, N2S4) { CheckId(kN2S4); }
TEST(MultiRoomLayout, N4S5) { CheckId(kN4S5); }
TEST(MultiRoomLayout, N6) { CheckId(kN6); }

TEST(MultiRoomLayout, PureAndEpisodeDependent) {
  for (const Reference* ref : {&kN2S4, &kN4S5, &kN6}) {
    const Task task = *TaskFromName(ref->id);
    EXPECT_EQ(GenerateTaskLayout(task, 1, 2, 3), GenerateTaskLayout(task, 1, 2, 3));
    std::vector<TaskLayout> distinct;
    for (int e = 0; e < 20; ++e) {
      const TaskLayout l = GenerateTaskLayout(task, 1, 2, static_cast<uint64_t>(e));
      if (std::find(distinct.begin(), distinct.end(), l) == distinct.end()) distinct.push_back(l);
    }
    EXPECT_EQ(distinct.size(), 20u) << ref->id;
  }
}

}  // namespace gridppo::engine::multi_room_test
