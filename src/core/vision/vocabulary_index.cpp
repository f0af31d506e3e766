// Vocabulary::Impl: upkeep of the nearest-neighbour index behind the vocabulary. New words are
// appended incrementally; once the index has doubled since its last build it is rebuilt from the
// active words, synchronously (first build, or background_rebuild off) or on a thread of its own
// while the current index keeps answering; the new index takes over a fixed number of calls later.
#include <algorithm>
#include <chrono>

#include "vision/vocabulary_impl.h"

namespace splam_mm {
namespace core {

using vision_internal::BackgroundBuild;
using vision_internal::kNoWord;
using vision_internal::kNotIndexed;
using vision_internal::Neighbor2;
using vision_internal::WordMatch;

const uint8_t* Vocabulary::Impl::descriptorOf(WordId id, const Word& w) const {
  if (w.index_id != kNotIndexed && index) return index->row(w.index_id);
  if (w.side_id != kNotIndexed && side) return side->row(w.side_id);
  for (const auto& p : pending) {
    if (p.first == id) return p.second.data();
  }
  return nullptr;
}

namespace {
void offer(WordMatch* m, WordId word, double distance) {
  if (word == kNoWord) return;
  if (m->word[0] == kNoWord || distance < m->distance[0]) {
    m->word[1] = m->word[0];
    m->distance[1] = m->distance[0];
    m->word[0] = word;
    m->distance[0] = distance;
  } else if (m->word[1] == kNoWord || distance < m->distance[1]) {
    m->word[1] = word;
    m->distance[1] = distance;
  }
}

void offerAll(const std::vector<Neighbor2>& nn, const std::vector<WordId>& to_word,
              std::vector<WordMatch>* out) {
  for (size_t q = 0; q < nn.size(); ++q) {
    for (int k = 0; k < 2; ++k) {
      const size_t id = nn[q].id[k];
      if (id != Neighbor2::kNone && id < to_word.size())
        offer(&(*out)[q], to_word[id], nn[q].distance[k]);
    }
  }
}
}  // namespace

std::vector<WordMatch> Vocabulary::Impl::nearest(const uint8_t* queries, size_t rows) const {
  std::vector<WordMatch> out(rows);
  std::vector<Neighbor2> nn;
  index->knn2(queries, rows, &nn);
  offerAll(nn, index_to_word, &out);
  if (side && side->points() > 0) {
    side->knn2(queries, rows, &nn);
    offerAll(nn, side_to_word, &out);
  }
  return out;
}

WordId Vocabulary::Impl::matchOf(const WordMatch& n) const {
  if (n.word[0] == kNoWord) return kNoWord;
  const bool exact = n.distance[0] == 0.0;
  double d2 = n.distance[1];
  bool has2 = n.word[1] != kNoWord;
  if (!has2 && config.kind == DescriptorKind::kBinary &&
      config.binary_index == BinaryIndexType::kLsh && words.size() >= 2) {
    // LSH only sees its buckets: a missing second neighbor counts as an unrelated descriptor,
    // at half the bits.
    d2 = 4.0 * dim;
    has2 = true;
  }
  if (!exact && !(has2 && n.distance[0] < config.nndr_ratio * d2)) return kNoWord;
  return n.word[0];
}

void Vocabulary::Impl::forget(const Word& w) {
  if (w.index_id != kNotIndexed && index) {
    index->remove(w.index_id);
    index_to_word[w.index_id] = kNoWord;
  }
  if (w.side_id != kNotIndexed && side) {
    side->remove(w.side_id);
    side_to_word[w.side_id] = kNoWord;
  }
}

void Vocabulary::Impl::ensureIndex() {
  if (!index) index = vision_internal::makeWordIndex(config, dim);
}

std::vector<uint8_t> Vocabulary::Impl::rowsOf(const std::vector<WordId>& ids) const {
  std::unordered_map<WordId, const uint8_t*> fresh;  // pending words: one lookup each, not a scan
  for (const auto& p : pending) fresh[p.first] = p.second.data();
  std::vector<uint8_t> rows(ids.size() * dim);
  for (size_t i = 0; i < ids.size(); ++i) {
    const Word& w = words.at(ids[i]);
    const uint8_t* d = w.index_id == kNotIndexed && w.side_id == kNotIndexed
                           ? fresh.at(ids[i])
                           : descriptorOf(ids[i], w);
    std::copy(d, d + dim, rows.begin() + i * dim);
  }
  return rows;
}

void Vocabulary::Impl::rebuild() {
  ensureIndex();
  std::vector<WordId> ids;
  ids.reserve(words.size());
  for (const auto& kv : words) ids.push_back(kv.first);
  std::sort(ids.begin(), ids.end());
  const std::vector<uint8_t> rows = rowsOf(ids);
  index->build(rows.data(), ids.size());  // the old rows are dropped only now
  for (size_t i = 0; i < ids.size(); ++i) words[ids[i]].index_id = i;
  index_to_word = ids;
  points_at_build = ids.size();
  pending.clear();
  ++builds;
}

void Vocabulary::Impl::appendTo(WordIndex* target, std::vector<WordId>* to_word, bool side_index) {
  std::vector<uint8_t> rows(pending.size() * dim);
  for (size_t i = 0; i < pending.size(); ++i) {
    std::copy(pending[i].second.begin(), pending[i].second.end(), rows.begin() + i * dim);
    Word& w = words[pending[i].first];
    (side_index ? w.side_id : w.index_id) = target->points() + i;
    to_word->push_back(pending[i].first);
  }
  target->add(rows.data(), pending.size());
  pending.clear();
}

void Vocabulary::Impl::startBackgroundBuild() {
  auto b = std::make_unique<BackgroundBuild>();
  for (const auto& kv : words)
    if (kv.second.index_id != kNotIndexed) b->ids.push_back(kv.first);
  std::sort(b->ids.begin(), b->ids.end());
  std::vector<uint8_t> rows = rowsOf(b->ids);
  const size_t n = b->ids.size();
  b->result = std::async(std::launch::async, [cfg = config, d = dim, rows = std::move(rows), n] {
    std::unique_ptr<WordIndex> fresh = vision_internal::makeWordIndex(cfg, d);
    fresh->build(rows.data(), n);
    return fresh;
  });
  building = std::move(b);
  if (config.rebuild_wait) side = vision_internal::makeExactWordIndex(config, dim);
  side_to_word.clear();
}

namespace {
/** Words indexed since the background index was started that it lacks; beyond this many, they
 *  are added to it on its thread too (a catch-up round) rather than at the swap. */
constexpr size_t kCatchUpWords = 1000;
}  // namespace

std::vector<WordId> Vocabulary::Impl::indexedSince(
    const std::unordered_map<WordId, size_t>& row_of) const {
  std::vector<WordId> later;
  for (const auto& kv : words) {
    const Word& w = kv.second;
    if (!row_of.count(kv.first) && (w.index_id != kNotIndexed || w.side_id != kNotIndexed))
      later.push_back(kv.first);
  }
  std::sort(later.begin(), later.end());
  return later;
}

void Vocabulary::Impl::catchUp(std::unique_ptr<WordIndex> fresh, const std::vector<WordId>& later) {
  std::vector<uint8_t> rows = rowsOf(later);
  building->ids.insert(building->ids.end(), later.begin(), later.end());
  const size_t n = later.size();
  building->result = std::async(
      std::launch::async, [fresh = std::move(fresh), rows = std::move(rows), n]() mutable {
        fresh->add(rows.data(), n);
        return std::move(fresh);
      });
}

bool Vocabulary::Impl::finishBackgroundBuild() {
  if (!building || ++building->calls < config.rebuild_swap_after) return false;
  if (!config.rebuild_wait &&
      building->result.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
    return false;
  }
  std::unique_ptr<WordIndex> fresh = building->result.get();  // waits only with rebuild_wait
  std::unordered_map<WordId, size_t> row_of;
  for (size_t i = 0; i < building->ids.size(); ++i) row_of[building->ids[i]] = i;
  const std::vector<WordId> later = indexedSince(row_of);
  if (!config.rebuild_wait && later.size() > kCatchUpWords) {
    catchUp(std::move(fresh), later);
    return false;
  }
  std::vector<WordId> to_word = std::move(building->ids);
  building.reset();
  for (size_t i = 0; i < to_word.size(); ++i) {
    if (!words.count(to_word[i])) {  // left the vocabulary since it was indexed there
      fresh->remove(i);
      row_of.erase(to_word[i]);
      to_word[i] = kNoWord;
    }
  }
  // The few words indexed since (side index, or the old one) go in as pending words.
  for (WordId id : later) {
    const uint8_t* d = descriptorOf(id, words[id]);
    pending.emplace_back(id, std::vector<uint8_t>(d, d + dim));
  }
  for (auto& kv : words) {
    auto r = row_of.find(kv.first);
    kv.second.index_id = r == row_of.end() ? kNotIndexed : r->second;
    kv.second.side_id = kNotIndexed;
  }
  side.reset();
  side_to_word.clear();
  index = std::move(fresh);
  index_to_word = std::move(to_word);
  points_at_build = index_to_word.size();
  ++builds;
  return true;
}

bool Vocabulary::Impl::indexWords() {
  bool rebuilt = finishBackgroundBuild();
  if (pending.empty()) return rebuilt;
  ensureIndex();
  if (building) {  // see `side` in vocabulary_impl.h
    if (config.rebuild_wait)
      appendTo(side.get(), &side_to_word, true);
    else
      appendTo(index.get(), &index_to_word, false);
    return rebuilt;
  }
  const size_t total = index->points() + pending.size();
  const bool due = points_at_build == 0 || total >= 2 * points_at_build;
  if (due && (points_at_build == 0 || !config.background_rebuild)) {
    rebuild();
    return true;
  }
  if (due) {
    startBackgroundBuild();
    if (config.rebuild_wait)
      appendTo(side.get(), &side_to_word, true);
    else
      appendTo(index.get(), &index_to_word, false);
    return rebuilt;
  }
  appendTo(index.get(), &index_to_word, false);
  return rebuilt;
}

size_t Vocabulary::Impl::memoryBytes() const {
  size_t bytes = index ? index->memoryBytes() : 0;
  if (side) bytes += side->memoryBytes();
  bytes += (index_to_word.capacity() + side_to_word.capacity()) * sizeof(WordId);
  for (const auto& kv : words) bytes += 64 + kv.second.refs.capacity() * 16;
  for (const auto& kv : nodes) bytes += 64 + kv.second.words.capacity() * 8;
  return bytes;
}

}  // namespace core
}  // namespace splam_mm
