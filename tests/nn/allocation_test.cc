// Steady state allocates nothing: after the first call at a batch size, Forward/Backward, Infer and the PPO-style
// head functions make no heap allocation. malloc is interposed for this test binary (glibc's __libc_malloc does
// the work) and counted only inside the measured window, on the measuring thread.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdlib>

#include "nn/actor_critic.h"
#include "nn/adam.h"
#include "nn/categorical.h"
#include "nn/clip_grad_norm.h"
#include "test_util.h"

// Sanitizers own malloc; the interposition (and so this test) only exists in plain builds.
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define GRIDPPO_COUNT_MALLOC 1

extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* __libc_memalign(std::size_t, std::size_t);

namespace {
thread_local bool g_counting = false;
thread_local long g_allocations = 0;
}  // namespace

extern "C" void* malloc(std::size_t n) {
  if (g_counting) ++g_allocations;
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t a, std::size_t b) {
  if (g_counting) ++g_allocations;
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, std::size_t n) {
  if (g_counting) ++g_allocations;
  return __libc_realloc(p, n);
}
extern "C" int posix_memalign(void** out, std::size_t align, std::size_t n) {
  if (g_counting) ++g_allocations;
  *out = __libc_memalign(align, n);
  return *out ? 0 : 12;  // ENOMEM
}
extern "C" void* aligned_alloc(std::size_t align, std::size_t n) {
  if (g_counting) ++g_allocations;
  return __libc_memalign(align, n);
}
#endif

namespace gridppo::nn {
namespace {

#ifdef GRIDPPO_COUNT_MALLOC
TEST(AllocationTest, InterpositionSeesAllocations) {
  g_allocations = 0;
  g_counting = true;
  void* p = std::malloc(100);
  Matrix m(50, 50);
  g_counting = false;
  std::free(p);
  EXPECT_GE(g_allocations, 2);  // otherwise the zero counts below would prove nothing
}

TEST(AllocationTest, SteadyStateTrainingAndInferenceDoNotAllocate) {
  for (int batch : {64, 2048}) {
    ActorCritic net(ActorCriticConfig{}, 1);
    const Matrix obs = testing::RandomMatrix(147, batch, 2);
    const Matrix dl = testing::RandomMatrix(7, batch, 3), dv = testing::RandomMatrix(1, batch, 4);
    Matrix logp(7, batch), dz(7, batch), logits(7, batch), values(1, batch);
    std::vector<std::int32_t> actions(static_cast<std::size_t>(batch), 2);
    std::vector<float> lp(static_cast<std::size_t>(batch)), h(lp.size()), c(lp.size(), 0.1f);
    InferenceWorkspace ws;
    PackedPolicy packed;
    Adam adam(net.num_params());
    auto step = [&] {
      net.Forward(obs);
      LogSoftmax(net.logits(), logp);
      LogProb(logp, actions, lp);
      Entropy(logp, h);
      CategoricalBackward(logp, actions, c, c, dz);
      net.Backward(dl, dv);
      ClipGradNorm(net.grads(), 0.5f);
      adam.Step(net.params(), net.grads(), 1e-4);
      net.Infer(packed.Pack(net, net.params().data()), obs, ws, logits, values);
    };
    step();  // first call sizes the workspaces
    g_allocations = 0;
    g_counting = true;
    step();
    step();
    g_counting = false;
    EXPECT_EQ(g_allocations, 0) << "batch " << batch;
  }
}

TEST(AllocationTest, SteadyStateShardedTrainingDoesNotAllocate) {
  // Two shards' const Forward/Backward, each with its own workspace and gradient buffer, as ppo::PpoLoss runs them.
  for (int batch : {64, 512}) {
    ActorCritic net(ActorCriticConfig{}, 1);
    const Matrix obs = testing::RandomMatrix(147, batch, 2);
    const int half = batch / 2;
    const Matrix dl = testing::RandomMatrix(7, half, 3), dv = testing::RandomMatrix(1, half, 4);
    TrainingWorkspace ws[2];
    std::vector<float> grads[2];
    for (int s = 0; s < 2; ++s) {
      net.ReserveTraining(ws[s], half);
      grads[s].resize(net.num_params());
    }
    auto step = [&] {
      const PackedParams packed = net.PackParams();
      for (int s = 0; s < 2; ++s) {
        net.Forward(packed, obs.middleCols(s * half, half), ws[s]);
        net.Backward(ws[s], dl, dv, grads[s]);
      }
    };
    g_allocations = 0;
    g_counting = true;
    step();
    step();
    g_counting = false;
    EXPECT_EQ(g_allocations, 0) << "batch " << batch;  // reserved up front: not even the first step allocates
  }
}

#endif  // GRIDPPO_COUNT_MALLOC

}  // namespace
}  // namespace gridppo::nn
