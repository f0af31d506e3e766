#include "splam_mm/core/vision/vocabulary.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iterator>
#include <unordered_map>

#include "vision/vocabulary_impl.h"

namespace splam_mm {
namespace core {


Status VocabularyConfig::validate() const {
  if (!(nndr_ratio > 0.0 && nndr_ratio <= 1.0)) {
    return Status(StatusCode::kInvalidArgument, "vocabulary/nndr_ratio must be in (0, 1]");
  }
  if (kd_trees < 1) return Status(StatusCode::kInvalidArgument, "vocabulary/kd_trees must be >= 1");
  if (kmeans_branching < 2) {
    return Status(StatusCode::kInvalidArgument, "vocabulary/kmeans_branching must be >= 2");
  }
  if (kmeans_iterations < 1) {
    return Status(StatusCode::kInvalidArgument, "vocabulary/kmeans_iterations must be >= 1");
  }
  if (search_checks < 1) {
    return Status(StatusCode::kInvalidArgument, "vocabulary/search_checks must be >= 1");
  }
  if (rebuild_swap_after < 1) {
    return Status(StatusCode::kInvalidArgument, "vocabulary/rebuild_swap_after must be >= 1");
  }
  return Status::Ok();
}

namespace {
std::string lowercase(const std::string& name) {
  std::string n;
  for (char c : name) n += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return n;
}
}  // namespace

const char* floatIndexTypeName(FloatIndexType type) {
  return type == FloatIndexType::kKdTrees ? "kdtrees" : "kmeans";
}

Status parseFloatIndexType(const std::string& name, FloatIndexType* type) {
  const std::string n = lowercase(name);
  if (n == "kmeans")
    *type = FloatIndexType::kKMeans;
  else if (n == "kdtrees" || n == "kdtree")
    *type = FloatIndexType::kKdTrees;
  else
    return Status(StatusCode::kInvalidArgument,
                  "vocabulary/float_index: unknown index '" + name + "' (kmeans, kdtrees)");
  return Status::Ok();
}

const char* binaryIndexTypeName(BinaryIndexType type) {
  return type == BinaryIndexType::kLsh            ? "lsh"
         : type == BinaryIndexType::kHierarchical ? "hierarchical"
                                                  : "linear";
}

Status parseBinaryIndexType(const std::string& name, BinaryIndexType* type) {
  const std::string n = lowercase(name);
  if (n == "linear")
    *type = BinaryIndexType::kLinear;
  else if (n == "lsh")
    *type = BinaryIndexType::kLsh;
  else if (n == "hierarchical")
    *type = BinaryIndexType::kHierarchical;
  else
    return Status(StatusCode::kInvalidArgument,
                  "vocabulary/binary_index: unknown index '" + name + "' (linear, lsh, hierarchical)");
  return Status::Ok();
}

using vision_internal::kNoWord;
using vision_internal::kNotIndexed;

void Vocabulary::Impl::reference(NodeId node, const std::vector<WordId>& ids) {
  vision_internal::NodeEntry entry;
  std::vector<WordId> sorted;
  for (WordId id : ids)
    if (id >= 0) sorted.push_back(id);
  std::sort(sorted.begin(), sorted.end());
  for (WordId id : sorted) {
    if (!entry.words.empty() && entry.words.back().first == id)
      ++entry.words.back().second;
    else
      entry.words.emplace_back(id, 1);
  }
  entry.total = sorted.size();
  for (const auto& wc : entry.words) words[wc.first].refs.emplace_back(node, wc.second);
  nodes[node] = std::move(entry);
}
WordId Vocabulary::Impl::createWord(const std::vector<uint8_t>& descriptor, WordId id) {
  if (dim == 0) dim = static_cast<int>(descriptor.size());
  words.emplace(id, Word());
  pending.emplace_back(id, descriptor);
  next_id = std::max(next_id, id + 1);
  return id;
}
Vocabulary::Vocabulary(const VocabularyConfig& config) : impl_(new Impl) {
  impl_->config = config.validate().ok() ? config : VocabularyConfig();
  impl_->config.kind = config.kind;
}

Vocabulary::~Vocabulary() = default;

const VocabularyConfig& Vocabulary::config() const { return impl_->config; }

Status Vocabulary::addNewNode(NodeId node, std::vector<VisualWord>* words,
                              std::vector<WordDescriptor>* new_words, QuantizeStats* stats) {
  if (words == nullptr) return Status(StatusCode::kInvalidArgument, "addNewNode: null words");
  Impl& m = *impl_;
  if (m.nodes.count(node)) {
    return Status(StatusCode::kInvalidArgument,
                  "vocabulary: node " + std::to_string(node) + " is already referenced");
  }
  QuantizeStats local;
  std::vector<size_t> valid;
  for (size_t i = 0; i < words->size(); ++i) {
    VisualWord& w = (*words)[i];
    w.word_id = kNoWord;
    if (m.dim == 0 && !w.descriptor.empty()) m.dim = static_cast<int>(w.descriptor.size());
    if (m.usable(w.descriptor))
      valid.push_back(i);
    else
      ++local.skipped;
  }
  std::vector<vision_internal::WordMatch> nn;
  if (!valid.empty() && m.words.size() >= 1 && m.index) {
    std::vector<uint8_t> queries(valid.size() * m.dim);
    for (size_t k = 0; k < valid.size(); ++k) {
      const auto& d = (*words)[valid[k]].descriptor;
      std::copy(d.begin(), d.end(), queries.begin() + k * m.dim);
    }
    nn = m.nearest(queries.data(), valid.size());
  }
  std::vector<WordId> ids;
  for (size_t k = 0; k < valid.size(); ++k) {
    VisualWord& w = (*words)[valid[k]];
    const WordId match = k < nn.size() ? m.matchOf(nn[k]) : kNoWord;
    if (match != kNoWord) {
      w.word_id = match;
      ++local.matched;
    } else {
      w.word_id = m.createWord(w.descriptor, m.next_id);
      if (new_words) new_words->emplace_back(w.word_id, w.descriptor);
      ++local.new_words;
    }
    ids.push_back(w.word_id);
  }
  local.rebuilt = m.indexWords();
  m.reference(node, ids);
  if (stats) *stats = local;
  return Status::Ok();
}

std::vector<WordId> Vocabulary::missingWords(const std::vector<VisualWord>& words) const {
  std::vector<WordId> out;
  for (const auto& w : words) {
    if (w.word_id >= 0 && !impl_->words.count(w.word_id)) out.push_back(w.word_id);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

Status Vocabulary::restoreWords(const std::vector<WordDescriptor>& words) {
  Impl& m = *impl_;
  for (const auto& wd : words) {
    if (wd.first < 0 || m.words.count(wd.first)) continue;
    if (!m.usable(wd.second)) {
      m.indexWords();
      return Status(StatusCode::kInvalidArgument, "vocabulary: word " + std::to_string(wd.first) +
                                                      " has a descriptor of " +
                                                      std::to_string(wd.second.size()) +
                                                      " bytes, expected " + std::to_string(m.dim));
    }
    m.createWord(wd.second, wd.first);
  }
  m.indexWords();
  return Status::Ok();
}

Status Vocabulary::addExistingNode(NodeId node, const std::vector<VisualWord>& words,
                                   int* restored_from_node) {
  Impl& m = *impl_;
  if (m.nodes.count(node)) {
    return Status(StatusCode::kInvalidArgument,
                  "vocabulary: node " + std::to_string(node) + " is already referenced");
  }
  std::vector<WordId> fresh, ids;
  for (const auto& w : words) {
    if (w.word_id < 0) continue;
    if (!m.words.count(w.word_id)) {
      if (!m.usable(w.descriptor)) continue;  // unknown word without descriptor: ignored
      fresh.push_back(m.createWord(w.descriptor, w.word_id));
    }
    ids.push_back(w.word_id);
  }
  m.indexWords();
  m.reference(node, ids);
  if (restored_from_node) *restored_from_node = static_cast<int>(fresh.size());
  return Status::Ok();
}

size_t Vocabulary::removeNode(NodeId node) {
  Impl& m = *impl_;
  auto it = m.nodes.find(node);
  if (it == m.nodes.end()) return 0;
  size_t removed = 0;
  for (const auto& wc : it->second.words) {
    auto wit = m.words.find(wc.first);
    if (wit == m.words.end()) continue;
    auto& refs = wit->second.refs;
    for (size_t i = 0; i < refs.size(); ++i) {
      if (refs[i].first == node) {
        refs[i] = refs.back();
        refs.pop_back();
        break;
      }
    }
    if (refs.empty()) {
      m.forget(wit->second);
      m.words.erase(wit);
      ++removed;
    }
  }
  m.nodes.erase(it);
  return removed;
}

bool Vocabulary::hasNode(NodeId node) const { return impl_->nodes.count(node) > 0; }
bool Vocabulary::hasWord(WordId word) const { return impl_->words.count(word) > 0; }
size_t Vocabulary::wordCount() const { return impl_->words.size(); }
size_t Vocabulary::nodeCount() const { return impl_->nodes.size(); }

size_t Vocabulary::nodeWordCount(NodeId node) const {
  auto it = impl_->nodes.find(node);
  return it == impl_->nodes.end() ? 0 : it->second.total;
}

const std::vector<std::pair<WordId, int>>* Vocabulary::nodeWords(NodeId node) const {
  auto it = impl_->nodes.find(node);
  return it == impl_->nodes.end() ? nullptr : &it->second.words;
}

const std::vector<std::pair<NodeId, int>>* Vocabulary::references(WordId word) const {
  auto it = impl_->words.find(word);
  return it == impl_->words.end() ? nullptr : &it->second.refs;
}

std::vector<uint8_t> Vocabulary::wordDescriptor(WordId word) const {
  auto it = impl_->words.find(word);
  if (it == impl_->words.end()) return {};
  const uint8_t* d = impl_->descriptorOf(word, it->second);
  return d ? std::vector<uint8_t>(d, d + impl_->dim) : std::vector<uint8_t>();
}

WordId Vocabulary::nextWordId() const { return impl_->next_id; }
void Vocabulary::setNextWordId(WordId next) { impl_->next_id = std::max(impl_->next_id, next); }
int Vocabulary::descriptorBytes() const { return impl_->dim; }
int Vocabulary::buildCount() const { return impl_->builds; }
size_t Vocabulary::indexedPoints() const { return impl_->index ? impl_->index->points() : 0; }

size_t Vocabulary::memoryBytes() const { return impl_->memoryBytes(); }

double similarityRatio(const std::vector<VisualWord>& a, const std::vector<VisualWord>& b) {
  std::vector<WordId> wa, wb;
  for (const auto& w : a)
    if (w.word_id >= 0) wa.push_back(w.word_id);
  for (const auto& w : b)
    if (w.word_id >= 0) wb.push_back(w.word_id);
  if (wa.empty() || wb.empty()) return 0.0;
  std::sort(wa.begin(), wa.end());
  std::sort(wb.begin(), wb.end());
  std::vector<WordId> common;
  std::set_intersection(wa.begin(), wa.end(), wb.begin(), wb.end(), std::back_inserter(common));
  return static_cast<double>(common.size()) / static_cast<double>(std::max(wa.size(), wb.size()));
}

}  // namespace core
}  // namespace splam_mm
