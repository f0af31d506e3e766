// splam_bench_lcd: time of one loop closure detection step (quantization of a new node's 400
// descriptors + TF-IDF likelihood + Bayes posterior) against a WM of 1,000 / 5,000 / 20,000 nodes
// of 400 words each, and memory per WM node. Synthetic, seeded descriptors (SIFT-like, 128 bytes).
//
//   splam_bench_lcd [--sizes 1000,5000,20000] [--queries 100] [--seed 1] [--float-index kmeans]
//                   [--kmeans-iterations 1] [--search-checks 32] [--growth] [--sync-rebuild]
//   splam_bench_lcd --images DIR [--gt GT] [--threads N] [splam_lcd options]
//
// --images: splam_lcd's pipeline over a real image folder instead, with the time of each stage per
// image (read, extract, quantize, likelihood, posterior, verify, memory; median, p99, max) and
// where the ground-truth loops are lost (lcd_stage_bench.h). --threads 1: OpenCV on one core.
//
// --growth: instead, from the filled vocabulary, adds nodes of 400 new descriptors each until the
// index has doubled and its rebuild has taken over, and prints the time per node (median, p99,
// max): the stall a rebuild causes, on the background thread (default) or synchronous.
//
// World: node k sees the 400 consecutive words [100 k, 100 k + 400) of a word list, so consecutive
// nodes overlap by 3/4 like the views of a moving robot, and the vocabulary holds ~100 words per
// node. A query revisits a random node: 300 of its words (with noise) and 100 new descriptors.
// The query node is removed after each timed step (not timed) so that WM keeps its size.
#include <malloc.h>
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_usage.h"
#include "lcd_stage_bench.h"
#include "splam_mm/core/vision/loop_closure.h"
#include "sample_stats.h"

using namespace splam_mm::core;

namespace {

constexpr int kWords = 400, kStride = 100, kDim = 128;

/** Resident memory (MB) after giving freed heap back to the system (glibc keeps it otherwise). */
double rssMb() {
  malloc_trim(0);
  std::ifstream f("/proc/self/statm");
  long pages = 0, resident = 0;
  f >> pages >> resident;
  return resident * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

std::vector<uint8_t> randomDescriptor(std::mt19937* rng) {
  std::uniform_int_distribution<int> u(0, 255);
  std::vector<uint8_t> d(kDim);
  for (auto& v : d) v = static_cast<uint8_t>(u(*rng));
  return d;
}

/** CPU time of this thread (ms): robust to other processes sharing the cores. */
double cpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

using splam_mm::tools::quantile;

void bench(int n_nodes, int queries, uint32_t seed, const LoopClosureConfig& config) {
  std::mt19937 rng(seed);
  const double rss0 = rssMb();
  LoopClosureDetector detector(config);
  const int n_word_ids = kStride * (n_nodes - 1) + kWords;
  auto t0 = std::chrono::steady_clock::now();
  {
    std::vector<WordDescriptor> all;
    all.reserve(n_word_ids);
    for (int w = 0; w < n_word_ids; ++w) all.emplace_back(w + 1, randomDescriptor(&rng));
    detector.vocabulary().restoreWords(all);
  }
  for (int k = 0; k < n_nodes; ++k) {
    std::vector<VisualWord> words(kWords);
    for (int i = 0; i < kWords; ++i) words[i].word_id = kStride * k + i + 1;
    detector.addRetrievedNode(k + 1, words, k > 0 ? std::vector<NodeId>{k} : std::vector<NodeId>{});
  }
  const double fill_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double rss1 = rssMb();
  std::uniform_int_distribution<int> pick(1, n_nodes), noise(-3, 3);
  std::vector<double> ms, quantize_ms, cpu_ms;
  int revisit_found = 0;
  for (int q = 0; q < queries; ++q) {
    const NodeId target = pick(rng);
    std::vector<VisualWord> words(kWords);
    for (int i = 0; i < kWords; ++i) {
      if (i < 300) {
        words[i].descriptor = detector.vocabulary().wordDescriptor(kStride * (target - 1) + i + 1);
        for (auto& b : words[i].descriptor)
          b = static_cast<uint8_t>(std::clamp(b + noise(rng), 0, 255));
      } else {
        words[i].descriptor = randomDescriptor(&rng);
      }
    }
    const NodeId id = n_nodes + 1 + q;
    const double c0 = cpuMs();
    const auto t = std::chrono::steady_clock::now();
    LoopClosureResult r;
    detector.addNode(id, &words);
    const auto tq = std::chrono::steady_clock::now();
    detector.detect(id, &r);
    const auto td = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(td - t).count());
    quantize_ms.push_back(std::chrono::duration<double, std::milli>(tq - t).count());
    cpu_ms.push_back(cpuMs() - c0);
    revisit_found += std::abs(r.best_likelihood_id - target) <= 3;
    detector.removeNode(id);
  }
  std::printf(
      "WM %5d nodes x %d words: vocabulary %8zu words, step median %7.2f ms, p99 %7.2f ms, "
      "max %7.2f ms (quantization median %.2f, p99 %.2f; CPU time median %.2f, p99 %.2f) | memory "
      "per WM node: %.1f KB measured (RSS), %.1f KB estimated | "
      "fill %.1f s | best likelihood on the revisited node (+-3) %d/%d\n",
      n_nodes, kWords, detector.vocabulary().wordCount(), quantile(ms, 0.5), quantile(ms, 0.99),
      quantile(ms, 1.0), quantile(quantize_ms, 0.5), quantile(quantize_ms, 0.99),
      quantile(cpu_ms, 0.5), quantile(cpu_ms, 0.99), (rss1 - rss0) * 1024.0 / n_nodes,
      detector.vocabulary().memoryBytes() / 1024.0 / n_nodes, fill_s, revisit_found, queries);
  std::fflush(stdout);
}

/** Fills a vocabulary of `n_nodes` nodes, then grows it by fresh nodes past its next rebuild. */
void growth(int n_nodes, uint32_t seed, const LoopClosureConfig& config) {
  std::mt19937 rng(seed);
  LoopClosureDetector detector(config);
  const int n_word_ids = kStride * (n_nodes - 1) + kWords;
  {
    std::vector<WordDescriptor> all;
    for (int w = 0; w < n_word_ids; ++w) all.emplace_back(w + 1, randomDescriptor(&rng));
    detector.vocabulary().restoreWords(all);
  }
  const int builds0 = detector.vocabulary().buildCount();
  std::vector<double> ms;
  NodeId id = 1;
  while (detector.vocabulary().buildCount() == builds0 && id < 100000) {
    std::vector<VisualWord> words(kWords);
    for (auto& w : words) w.descriptor = randomDescriptor(&rng);
    const auto t = std::chrono::steady_clock::now();
    detector.addNode(id++, &words);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t)
                     .count());
  }
  std::printf(
      "growth from %8d words (%s rebuild): %5zu nodes of %d new words until the rebuilt index "
      "took over; per node median %7.2f ms, p99 %8.2f ms, max %9.2f ms; vocabulary now %zu "
      "words\n",
      n_word_ids, config.vocabulary.background_rebuild ? "background" : "synchronous", ms.size(),
      kWords, quantile(ms, 0.5), quantile(ms, 0.99), quantile(ms, 1.0),
      detector.vocabulary().wordCount());
  std::fflush(stdout);
}

}  // namespace

const char kUsage[] =
    "usage: splam_bench_lcd [--sizes 1000,5000,20000] [--queries N] [--seed S] [--float-index kmeans|kdtrees]\n"
    "                       [--kmeans-iterations N] [--search-checks N] [--growth] [--sync-rebuild]\n"
    "  time of one loop closure detection step against WMs of the given sizes (synthetic, seeded)\n"
    "usage: splam_bench_lcd --images DIR [--gt GT] [--threads N] [splam_lcd options]\n"
    "  splam_lcd's pipeline over an image folder: time of each stage per image, loops lost per stage\n";

int main(int argc, char** argv) {
  using splam_mm::tools::usageError;
  if (splam_mm::tools::helpRequested(argc, argv)) return splam_mm::tools::printHelp(kUsage);
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) != "--images") continue;
    std::vector<char*> rest(argv, argv + argc);  // splam_lcd's options, IMAGE_DIR in place
    rest.erase(rest.begin() + i);
    return splam_lcd::runImageBench(argc - 1, rest.data());
  }
  std::vector<int> sizes{1000, 5000, 20000};
  int queries = 100;
  uint32_t seed = 1;
  LoopClosureConfig config;
  bool grow = false;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--growth") {
        grow = true;
        continue;
      }
      if (a == "--sync-rebuild") {
        config.vocabulary.background_rebuild = false;
        continue;
      }
      if (i + 1 >= argc) return usageError("splam_bench_lcd", a + " needs a value", kUsage);
      const std::string v = argv[++i];
      if (a == "--queries")
        queries = std::max(1, std::stoi(v));
      else if (a == "--seed")
        seed = static_cast<uint32_t>(std::stoul(v));
      else if (a == "--float-index") {
        if (!parseFloatIndexType(v, &config.vocabulary.float_index).ok()) {
          return usageError("splam_bench_lcd", "--float-index: kmeans or kdtrees", kUsage);
        }
      } else if (a == "--kmeans-iterations") {
        config.vocabulary.kmeans_iterations = std::max(1, std::stoi(v));
      } else if (a == "--search-checks") {
        config.vocabulary.search_checks = std::max(1, std::stoi(v));
      } else if (a == "--sizes") {
        sizes.clear();
        std::stringstream ss(v);
        for (std::string tok; std::getline(ss, tok, ',');) sizes.push_back(std::stoi(tok));
      } else {
        return usageError("splam_bench_lcd", "unknown option " + a, kUsage);
      }
    }
  } catch (const std::exception&) {
    return splam_mm::tools::usageError("splam_bench_lcd", "bad number in the options", kUsage);
  }
  std::printf(
      "splam_bench_lcd: quantization + TF-IDF likelihood + Bayes posterior per new node "
      "(%d queries, seed %u, float index %s)\n",
      queries, seed, floatIndexTypeName(config.vocabulary.float_index));
  for (int n : sizes) {
    if (grow)
      growth(n, seed, config);
    else
      bench(n, queries, seed, config);
  }
  return 0;
}
