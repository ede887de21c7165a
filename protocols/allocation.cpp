#include "hsc/protocols/allocation.hpp"

#include <algorithm>
#include <charconv>
#include <random>
#include <utility>

#include "hsc/base/sha256.hpp"
#include "hsc/protocols/text_file.hpp"

namespace hsc::protocols {
namespace {

constexpr const char* kHeader = "protocol_id,stratum,position,block,block_size,group";

std::string RatioText(const Protocol& protocol) {
  std::string names;
  std::string ratio;
  for (std::size_t i = 0; i < protocol.groups.size(); ++i) {
    names += (i > 0 ? ":" : "") + protocol.groups[i].id;
    ratio += (i > 0 ? ":" : "") + std::to_string(protocol.groups[i].ratio);
  }
  return names + " = " + ratio;
}

// Uniform in [0, n) by rejection: exact, and the same on every standard library.
std::uint64_t UniformBelow(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t limit = std::mt19937_64::max() - std::mt19937_64::max() % n;
  std::uint64_t draw = rng();
  while (draw >= limit) draw = rng();
  return draw % n;
}

std::vector<std::string> Split(std::string_view line, char separator) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = line.find(separator, start);
    fields.emplace_back(
        line.substr(start, end == std::string_view::npos ? line.npos : end - start));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return fields;
}

bool ParsePositiveInt(const std::string& text, int* out) {
  if (text.empty() || text.size() > 9 || text[0] == '0') return false;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), *out);
  return result.ec == std::errc() && result.ptr == text.data() + text.size() && *out > 0;
}

}  // namespace

std::vector<std::string> Strata(const Protocol& protocol) {
  std::vector<std::string> keys = {""};
  for (const StratificationFactor& factor : protocol.stratification) {
    std::vector<std::string> next;
    for (const std::string& prefix : keys) {
      for (const std::string& level : factor.levels) {
        next.push_back(prefix + (prefix.empty() ? "" : ";") + factor.id + "=" + level);
      }
    }
    keys = std::move(next);
  }
  if (protocol.stratification.empty()) keys = {"all"};
  return keys;
}

std::string StratumKey(const Protocol& protocol, const std::map<std::string, std::string>& levels) {
  for (const auto& [factor_id, level] : levels) {
    const bool known =
        std::any_of(protocol.stratification.begin(), protocol.stratification.end(),
                    [&](const StratificationFactor& f) { return f.id == factor_id; });
    if (!known) {
      throw AllocationError("stratification factor \"" + factor_id +
                            "\": not a factor of protocol " + protocol.id);
    }
  }
  if (protocol.stratification.empty()) return "all";
  std::string key;
  for (const StratificationFactor& factor : protocol.stratification) {
    std::string expected;
    for (const std::string& l : factor.levels) expected += (expected.empty() ? "" : ", ") + l;
    const auto it = levels.find(factor.id);
    if (it == levels.end()) {
      throw AllocationError("stratification factor \"" + factor.id +
                            "\": missing; expected one of " + expected);
    }
    if (std::find(factor.levels.begin(), factor.levels.end(), it->second) == factor.levels.end()) {
      throw AllocationError("stratification factor \"" + factor.id + "\": expected one of " +
                            expected + ", got \"" + it->second + "\"");
    }
    key += (key.empty() ? "" : ";") + factor.id + "=" + it->second;
  }
  return key;
}

AllocationTableData GenerateAllocationTable(const Protocol& protocol, std::uint64_t seed,
                                            int size_per_stratum,
                                            const std::vector<int>& block_sizes) {
  const int ratio_sum = RatioSum(protocol);
  if (ratio_sum <= 0)
    throw AllocationError("protocol " + protocol.id + ": expected groups with ratios");
  if (block_sizes.empty()) throw AllocationError("block sizes: expected at least one");
  for (int size : block_sizes) {
    if (size <= 0 || size % ratio_sum != 0 || size > 10000) {
      throw AllocationError("block size " + std::to_string(size) +
                            ": expected a positive multiple (at most 10000) of the ratio sum " +
                            std::to_string(ratio_sum) + " (" + RatioText(protocol) + ")");
    }
  }
  if (size_per_stratum < 1 || size_per_stratum > 100000) {
    throw AllocationError("table size " + std::to_string(size_per_stratum) +
                          ": expected rows per stratum in [1, 100000]");
  }
  std::mt19937_64 rng(seed);
  AllocationTableData table;
  table.protocol_id = protocol.id;
  for (const std::string& stratum : Strata(protocol)) {
    int position = 0;
    int block = 0;
    while (position < size_per_stratum) {
      const int size = block_sizes[UniformBelow(rng, block_sizes.size())];
      ++block;
      std::vector<const Group*> content;
      for (const Group& g : protocol.groups) {
        for (int i = 0; i < g.ratio * (size / ratio_sum); ++i) content.push_back(&g);
      }
      for (std::size_t i = content.size() - 1; i > 0; --i) {
        std::swap(content[i], content[UniformBelow(rng, i + 1)]);
      }
      for (const Group* g : content) {
        table.rows.push_back(AllocationRow{stratum, ++position, block, size, g->id});
      }
    }
  }
  return table;
}

std::string WriteAllocationCsv(const AllocationTableData& table) {
  std::string out = std::string(kHeader) + "\n";
  for (const AllocationRow& r : table.rows) {
    out += table.protocol_id + "," + r.stratum + "," + std::to_string(r.position) + "," +
           std::to_string(r.block) + "," + std::to_string(r.block_size) + "," + r.group_id + "\n";
  }
  return out;
}

AllocationTableData ReadAllocationCsv(const Protocol& protocol, std::string_view csv_text,
                                      const std::string& source) {
  if (const auto problem = ImportedTextProblem(csv_text)) {
    throw AllocationError(source + ":1: " + *problem);
  }
  const int ratio_sum = RatioSum(protocol);
  if (ratio_sum <= 0)
    throw AllocationError("protocol " + protocol.id + ": expected groups with ratios");
  const std::vector<std::string> strata = Strata(protocol);
  std::string group_list;
  for (const Group& g : protocol.groups) group_list += (group_list.empty() ? "" : ", ") + g.id;

  struct Progress {
    int position = 0;
    int block = 0;
    int block_size = 0;
    int block_rows = 0;
    std::map<std::string, int> block_counts;
    std::size_t first_line = 0;
  };
  std::map<std::string, Progress> progress;
  std::vector<std::string> order;

  std::size_t line_number = 0;
  const auto fail = [&](const std::string& column, const std::string& message) {
    throw AllocationError(source + ":" + std::to_string(line_number) +
                          (column.empty() ? "" : ": column " + column) + ": " + message);
  };
  const auto check_block_complete = [&](const std::string& stratum, Progress& p) {
    if (p.block == 0) return;
    if (p.block_rows != p.block_size) {
      fail("block", "expected block " + std::to_string(p.block) + " of stratum " + stratum +
                        " to have " + std::to_string(p.block_size) + " rows, got " +
                        std::to_string(p.block_rows));
    }
    for (const Group& g : protocol.groups) {
      const int expected = g.ratio * (p.block_size / ratio_sum);
      if (p.block_counts[g.id] != expected) {
        fail("group", "expected block " + std::to_string(p.block) + " of stratum " + stratum +
                          " to hold " + std::to_string(expected) + " of group " + g.id + " (" +
                          RatioText(protocol) + "), got " + std::to_string(p.block_counts[g.id]));
      }
    }
  };

  AllocationTableData table;
  table.protocol_id = protocol.id;
  std::size_t start = 0;
  bool header_seen = false;
  while (start < csv_text.size()) {
    std::size_t end = csv_text.find('\n', start);
    if (end == std::string_view::npos) end = csv_text.size();
    std::string_view line = csv_text.substr(start, end - start);
    start = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!header_seen) {
      if (line != kHeader) fail("", std::string("expected the header \"") + kHeader + "\"");
      header_seen = true;
      continue;
    }
    if (line.empty()) {
      if (start < csv_text.size()) fail("", "expected a row, got an empty line");
      break;
    }
    const std::vector<std::string> f = Split(line, ',');
    if (f.size() != 6)
      fail("", "expected 6 comma-separated fields, got " + std::to_string(f.size()));
    if (f[0] != protocol.id) {
      fail("protocol_id",
           "expected \"" + protocol.id + "\" (the protocol's id), got \"" + f[0] + "\"");
    }
    AllocationRow row;
    row.stratum = f[1];
    if (std::find(strata.begin(), strata.end(), row.stratum) == strata.end()) {
      fail("stratum", "expected a stratum of protocol " + protocol.id + ", got \"" + f[1] + "\"");
    }
    auto [it, fresh] = progress.try_emplace(row.stratum);
    Progress& p = it->second;
    if (fresh) {
      order.push_back(row.stratum);
      p.first_line = line_number;
    } else if (order.back() != row.stratum) {
      fail("stratum", "expected the rows of a stratum together; " + row.stratum +
                          " already appeared before line " + std::to_string(line_number));
    }
    if (!ParsePositiveInt(f[2], &row.position) || row.position != p.position + 1) {
      fail("position", "expected " + std::to_string(p.position + 1) + ", got \"" + f[2] + "\"");
    }
    if (!ParsePositiveInt(f[3], &row.block) || (row.block != p.block && row.block != p.block + 1)) {
      fail("block", "expected " + std::to_string(std::max(p.block, 1)) +
                        (p.block > 0 ? " or " + std::to_string(p.block + 1) : "") + ", got \"" +
                        f[3] + "\"");
    }
    if (!ParsePositiveInt(f[4], &row.block_size) || row.block_size % ratio_sum != 0) {
      fail("block_size", "expected a positive multiple of the ratio sum " +
                             std::to_string(ratio_sum) + ", got \"" + f[4] + "\"");
    }
    if (row.block == p.block + 1) {
      check_block_complete(row.stratum, p);
      p.block = row.block;
      p.block_size = row.block_size;
      p.block_rows = 0;
      p.block_counts.clear();
    } else if (row.block_size != p.block_size) {
      fail("block_size", "expected " + std::to_string(p.block_size) + " (the size of block " +
                             std::to_string(p.block) + "), got \"" + f[4] + "\"");
    }
    if (p.block_rows == p.block_size) {
      fail("block", "expected block " + std::to_string(p.block + 1) + ": block " +
                        std::to_string(p.block) + " already has its " +
                        std::to_string(p.block_size) + " rows");
    }
    row.group_id = f[5];
    if (FindGroup(protocol, row.group_id) == nullptr) {
      fail("group", "expected one of " + group_list + ", got \"" + f[5] + "\"");
    }
    p.position = row.position;
    ++p.block_rows;
    ++p.block_counts[row.group_id];
    table.rows.push_back(std::move(row));
  }
  if (!header_seen) {
    line_number = 1;
    fail("", std::string("expected the header \"") + kHeader + "\", got an empty file");
  }
  for (const std::string& stratum : order) check_block_complete(stratum, progress[stratum]);
  for (const std::string& stratum : strata) {
    if (progress.find(stratum) == progress.end()) {
      throw AllocationError(source + ": expected rows for every stratum; none for " + stratum);
    }
  }
  return table;
}

std::string AllocationTableSha256(const AllocationTableData& table) {
  return base::Sha256Hex(WriteAllocationCsv(table));
}

AllocationTable AllocationTable::Import(const Protocol& protocol, std::string_view csv_text,
                                        const std::string& source,
                                        const std::map<std::string, int>& already_revealed) {
  AllocationTableData data = ReadAllocationCsv(protocol, csv_text, source);
  AllocationTable table;
  table.protocol_id_ = data.protocol_id;
  table.sha256_ = AllocationTableSha256(data);
  for (AllocationRow& row : data.rows) {
    table.strata_[row.stratum].groups.push_back(std::move(row.group_id));
  }
  for (const auto& [stratum, count] : already_revealed) {
    const auto it = table.strata_.find(stratum);
    if (it == table.strata_.end()) {
      throw AllocationError(source + ": revealed rows of stratum \"" + stratum +
                            "\": not a stratum of the table");
    }
    if (count < 0 || static_cast<std::size_t>(count) > it->second.groups.size()) {
      throw AllocationError(source + ": revealed rows of stratum " + stratum +
                            ": expected a count in [0, rows of the stratum], got " +
                            std::to_string(count));
    }
    it->second.revealed = static_cast<std::size_t>(count);
  }
  return table;
}

int AllocationTable::RevealedCount(const std::string& stratum) const {
  const auto it = strata_.find(stratum);
  return it == strata_.end() ? 0 : static_cast<int>(it->second.revealed);
}

RevealedAllocation AllocationTable::RevealNext(const std::string& stratum) {
  const auto it = strata_.find(stratum);
  if (it == strata_.end()) {
    throw AllocationError("allocation table of " + protocol_id_ + ": no stratum \"" + stratum +
                          "\"");
  }
  Stratum& s = it->second;
  if (s.revealed >= s.groups.size()) {
    throw AllocationError("allocation table of " + protocol_id_ + ": stratum " + stratum +
                          " has no rows left after " + std::to_string(s.revealed) +
                          " allocations; the statistician must issue a larger table");
  }
  ++s.revealed;
  return RevealedAllocation{stratum, static_cast<int>(s.revealed), s.groups[s.revealed - 1]};
}

}  // namespace hsc::protocols
