// Damaged model files (issue 14): seeded mutants (truncated, bytes flipped,
// a range zeroed, bytes inserted) of a real predictor checkpoint, TorchScript
// module, VQ-VAE and CVAE checkpoint go through the real loaders. Each must
// either load (a change in bytes the reader ignores, such as the padding
// before a tensor, is harmless) or be refused with one line of InvalidInput
// naming the file; none may crash inside torch or escape as another error.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/script.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>

#include "core/error.h"
#include "core/random.h"
#include "core/test/error_of.h"
#include "learned/planners/cvae.h"
#include "learned/planners/vqvae.h"
#include "learned/torch/cvae_sampler.h"
#include "learned/torch/learned.h"
#include "learned/torch/net.h"
#include "learned/torch/vqvae_sampler.h"
#include "perception/world.h"
#include "socialnav/world/rule_based.h"

namespace hindsight {
namespace {

using ::hindsight::testing::ErrorOf;
using ::testing::StartsWith;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// Mutant `index` of `bytes`, drawn from Rng(DeriveSeed(seed, index)); `how`
// says what was done (to replay one: the same seed and index).
std::string Mutate(const std::string& bytes, std::uint64_t seed, int index, std::string* how) {
  Rng rng(DeriveSeed(seed, static_cast<std::uint64_t>(index)));
  std::string m = bytes;
  switch (rng.Below(4)) {
    case 0: {
      const std::size_t n = rng.Below(m.size());
      m.resize(n);
      *how = fmt::format("truncated to {} bytes", n);
      break;
    }
    case 1: {
      const int flips = 1 + static_cast<int>(rng.Below(8));
      *how = fmt::format("{} bytes changed at", flips);
      for (int i = 0; i < flips; ++i) {
        const std::size_t at = rng.Below(m.size());
        m[at] = static_cast<char>(m[at] ^ (1 + rng.Below(255)));
        *how += fmt::format(" {}", at);
      }
      break;
    }
    case 2: {
      const std::size_t at = rng.Below(m.size());
      const std::size_t n = std::min<std::size_t>(1 + rng.Below(256), m.size() - at);
      std::fill(m.begin() + static_cast<std::ptrdiff_t>(at),
                m.begin() + static_cast<std::ptrdiff_t>(at + n), '\0');
      *how = fmt::format("{} bytes zeroed at {}", n, at);
      break;
    }
    default: {
      const std::size_t at = rng.Below(m.size() + 1);
      std::string inserted(1 + rng.Below(16), '\0');
      for (char& c : inserted) c = static_cast<char>(rng.Below(256));
      m.insert(at, inserted);
      *how = fmt::format("{} bytes inserted at {}", inserted.size(), at);
      break;
    }
  }
  return m;
}

struct Tally {
  int loaded = 0;
  int refused = 0;
};

// Writes `count` mutants of `original` to `path` in turn and loads each with
// `load`; `loaded` (may be empty) checks what a mutant that loads gave.
Tally LoadMutants(const std::string& original, const std::string& path, int count,
                  std::uint64_t seed, const std::function<void()>& load,
                  const std::function<void()>& loaded = {}) {
  Tally t;
  for (int i = 0; i < count; ++i) {
    std::string how;
    WriteBytes(path, Mutate(original, seed, i, &how));
    const std::string what = fmt::format("mutant {} (seed {}): {}", i, seed, how);
    try {
      load();
      ++t.loaded;
      if (loaded) loaded();
    } catch (const InvalidInput& e) {
      ++t.refused;
      const std::string message = e.what();
      EXPECT_THAT(message, StartsWith(path + ": ")) << what;
      EXPECT_EQ(message.find('\n'), std::string::npos) << what << ": " << message;
    } catch (const std::exception& e) {
      ADD_FAILURE() << what << ": not InvalidInput: " << e.what();
    }
  }
  std::filesystem::remove(path);
  return t;
}

void ExpectMostRefused(const Tally& t, int count, const std::string& kind) {
  EXPECT_EQ(t.loaded + t.refused, count) << kind;
  EXPECT_GE(t.refused, count * 9 / 10)
      << kind << ": " << t.loaded << " loaded, " << t.refused << " refused";
  std::printf("%s: %d mutants, %d loaded, %d refused\n", kind.c_str(), count, t.loaded, t.refused);
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("hindsight_damage_test." + std::to_string(::getpid()) + "." + name))
      .string();
}

// The committed tiny predictor checkpoint (a trained one, with its
// optimiser state): the fuzzers' seed too.
std::string TinyCheckpointPath() {
  return std::string(HINDSIGHT_SOURCE_DIR) + "/src/core/test/data/tiny_checkpoint.pt";
}

TEST(ModelFileDamageTest, DamageIsRefusedInOneLineNamingTheEntry) {
  const std::string original = Slurp(TinyCheckpointPath());
  const std::string path = TempPath("one.pt");
  std::string bytes = original;
  bytes[64 + 100] ^= 0x01;  // inside archive/data/0, the first tensor (its data at 64)
  WriteBytes(path, bytes);
  EXPECT_EQ(ErrorOf([&] { learned::LoadCheckpoint(path); }),
            path +
                ": not a hindsight predictor checkpoint (damaged: entry \"archive/data/0\" "
                "fails its CRC-32 check)");
  WriteBytes(path, original.substr(0, 1000));
  EXPECT_EQ(ErrorOf([&] { learned::LoadCheckpoint(path); }),
            path +
                ": not a hindsight predictor checkpoint (damaged: no zip "
                "end-of-central-directory record in its 1000 bytes: truncated, or not a "
                "PyTorch file)");
  EXPECT_THAT(ErrorOf([&] { learned::torch_impl::MakeTorchScriptPredictorFactory(path); }),
              StartsWith(path + ": not a TorchScript module (damaged: "));
  EXPECT_THAT(ErrorOf([&] { learned::planners::VqVaeSampler sampler(path); }),
              StartsWith(path + ": not a hindsight.vqvae/1 checkpoint (damaged: "));
  EXPECT_THAT(ErrorOf([&] { learned::planners::CvaeSampler sampler(path); }),
              StartsWith(path + ": not a hindsight.cvae/1 checkpoint (damaged: "));
  // Larger than any model file may be (a sparse file: nothing is read).
  std::filesystem::resize_file(path, learned::kMaxModelFileBytes + 1);
  EXPECT_EQ(ErrorOf([&] { learned::LoadCheckpoint(path); }),
            path + ": 2147483649 bytes, more than the 2 GiB a model file may have");
  std::filesystem::remove(path);
  EXPECT_EQ(ErrorOf([&] { learned::LoadCheckpoint(path); }), path + ": no such model file");
}

TEST(ModelFileDamageTest, PredictorCheckpointMutantsLoadTheSameModelOrAreRefused) {
  learned::UseOneTorchThread();
  const learned::Checkpoint reference = learned::LoadCheckpoint(TinyCheckpointPath());
  const std::string path = TempPath("predictor.pt");
  learned::Checkpoint got;
  const int kCount = 200;
  const Tally t = LoadMutants(
      Slurp(TinyCheckpointPath()), path, kCount, 14, [&] { got = learned::LoadCheckpoint(path); },
      [&] {  // only bytes the reader ignores changed: the same model
        EXPECT_EQ(got.config.ToJson(), reference.config.ToJson());
        EXPECT_EQ(got.history_json, reference.history_json);
        EXPECT_EQ(got.has_optimizer, reference.has_optimizer);
        const auto a = reference.net->named_parameters(), b = got.net->named_parameters();
        for (const auto& p : a) EXPECT_TRUE(torch::equal(p.value(), b[p.key()])) << p.key();
      });
  ExpectMostRefused(t, kCount, "predictor checkpoint");
}

TEST(ModelFileDamageTest, LearnedPredictorFactoryMutantsMakePredictorsOrAreRefused) {
  learned::UseOneTorchThread();
  const std::string path = TempPath("factory.pt");
  const int kCount = 60;
  const Tally t = LoadMutants(Slurp(TinyCheckpointPath()), path, kCount, 15,
                              [&] { learned::torch_impl::MakeLearnedPredictorFactory(path)(); });
  ExpectMostRefused(t, kCount, "learned: predictor");
}

TEST(ModelFileDamageTest, TorchScriptMutantsLoadOrAreRefused) {
  torch::jit::Module m("hindsight_test_model");
  m.define(R"JIT(
def forward(self, agents, poses, mask, ego_plan, ego_history):
    N = agents.size(0)
    A = agents.size(1)
    H = ego_plan.size(1)
    return torch.zeros([N, 1]), torch.zeros([N, A, 1, H, 2])
)JIT");
  const std::string original_path = TempPath("script_original.pt");
  m.save(original_path);
  const std::string original = Slurp(original_path);
  std::filesystem::remove(original_path);
  const std::string path = TempPath("script.pt");
  const int kCount = 120;
  const Tally t = LoadMutants(original, path, kCount, 16, [&] {
    learned::torch_impl::MakeTorchScriptPredictorFactory(path)();
  });
  ExpectMostRefused(t, kCount, "TorchScript module");
}

TEST(ModelFileDamageTest, VqVaeAndCvaeCheckpointMutantsLoadOrAreRefused) {
  learned::planners::VqVaeTrainOptions vq;
  vq.model.hidden = 8;
  vq.loop.epochs = 1;
  vq.loop.batch_size = 64;
  const std::string vq_path = TempPath("vqvae_original.pt");
  learned::planners::TrainVqVae(socialnav::RuleBasedGenerator().Generate(300, 0),
                                socialnav::SocialNavWorld(), vq, vq_path);
  learned::planners::CvaeTrainOptions cv;
  cv.model.hidden = 8;
  cv.loop.epochs = 1;
  const std::string cv_path = TempPath("cvae_original.pt");
  const perception::PerceptionWorld world;
  learned::planners::TrainCvae(world.Generate(200, 0), world, cv, cv_path);

  const int kCount = 100;
  const std::string path = TempPath("genplan.pt");
  const Tally v = LoadMutants(Slurp(vq_path), path, kCount, 17,
                              [&] { learned::planners::VqVaeSampler sampler(path); });
  ExpectMostRefused(v, kCount, "VQ-VAE checkpoint");
  const Tally c = LoadMutants(Slurp(cv_path), path, kCount, 18,
                              [&] { learned::planners::CvaeSampler sampler(path); });
  ExpectMostRefused(c, kCount, "CVAE checkpoint");
  std::filesystem::remove(vq_path);
  std::filesystem::remove(cv_path);
}

}  // namespace
}  // namespace hindsight
