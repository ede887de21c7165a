#pragma once

// Concealed randomisation (REDCap/CONSORT practice, ARCHITECTURE §6). A statistician generates a
// stratified permuted-block table from a seed they keep (GenerateAllocationTable, written as CSV
// by WriteAllocationCsv); the study imports the CSV into an AllocationTable, which reveals
// exactly one row of a stratum per eligible enrolment and offers nothing about later rows.
//
// Exact group sizes are not guaranteed: every stratum is balanced after each complete block,
// but enrolment stops wherever recruitment stops, mid-block and in several strata at once, so
// the final groups are only close to the ratio (off by at most one block per stratum).

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "hsc/protocols/protocol.hpp"

namespace hsc::protocols {

/// Bad allocation input: a block size, a table file, a stratum, or a table run out of rows.
class AllocationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One row of the statistician's table.
struct AllocationRow {
  std::string stratum;  ///< StratumKey() of the stratum.
  int position = 0;     ///< 1-based order of allocation within the stratum.
  int block = 0;        ///< 1-based block number within the stratum.
  int block_size = 0;   ///< Rows in that block, a multiple of RatioSum().
  std::string group_id;
  bool operator==(const AllocationRow&) const = default;
};

/// The whole table, for the statistician and for tests; the study never holds one of these
/// beyond AllocationTable::Import.
struct AllocationTableData {
  std::string protocol_id;
  std::vector<AllocationRow> rows;  ///< Stratum by stratum, each in position order.
  bool operator==(const AllocationTableData&) const = default;
};

/// Every stratum of the protocol in a fixed order: the combinations of the factors' levels, the
/// first factor varying slowest. Without factors, the one stratum "all".
std::vector<std::string> Strata(const Protocol& protocol);

/// The stratum key "factor=level;factor=level" (factors in protocol order) for a participant.
/// @throws AllocationError when a factor is missing, unknown, or has an unknown level.
std::string StratumKey(const Protocol& protocol, const std::map<std::string, std::string>& levels);

/// Stratified permuted blocks. For each stratum in Strata() order, blocks are appended until
/// the stratum has at least `size_per_stratum` rows (whole blocks only, so a stratum may get up
/// to one block more). Each block's size is drawn uniformly from `block_sizes`; a block holds
/// ratio × size / RatioSum rows of each group, uniformly shuffled (Fisher–Yates). Randomness:
/// std::mt19937_64 seeded with `seed`, bounded draws by rejection, so a seed gives the same
/// table on every platform.
/// @throws AllocationError if a block size is not a positive multiple of RatioSum(), the list is
///         empty, or size_per_stratum is not in [1, 100000].
AllocationTableData GenerateAllocationTable(const Protocol& protocol, std::uint64_t seed,
                                            int size_per_stratum,
                                            const std::vector<int>& block_sizes);

/// CSV with the header "protocol_id,stratum,position,block,block_size,group", one row per line,
/// '\n' line ends. The seed is not in it.
std::string WriteAllocationCsv(const AllocationTableData& table);

/// Reads and checks a table CSV against the protocol (header, protocol id, strata, groups,
/// consecutive positions and blocks, block sizes and each block's composition, every stratum
/// present). Accepts '\r\n' line ends.
/// @throws AllocationError naming `source`, the line, the column and what was expected.
AllocationTableData ReadAllocationCsv(const Protocol& protocol, std::string_view csv_text,
                                      const std::string& source);

/// SHA-256 of the table's canonical CSV (WriteAllocationCsv), hex: the fingerprint the study
/// stores. Independent of the line ends of the imported file.
std::string AllocationTableSha256(const AllocationTableData& table);

/// The one row an enrolment reveals.
struct RevealedAllocation {
  std::string stratum;
  int position = 0;  ///< 1-based within the stratum.
  std::string group_id;
};

/// An imported table that reveals rows one at a time, in order, per stratum. It offers no way
/// to read an unrevealed row (no iteration, no count of remaining rows, no printing).
class AllocationTable {
 public:
  /// Imports a table; `already_revealed` gives, per stratum, how many rows earlier enrolments
  /// revealed (as stored by the study), so revealing resumes after them.
  /// @throws AllocationError for an invalid table or a count beyond a stratum's rows.
  static AllocationTable Import(const Protocol& protocol, std::string_view csv_text,
                                const std::string& source,
                                const std::map<std::string, int>& already_revealed = {});

  AllocationTable(AllocationTable&&) = default;
  AllocationTable& operator=(AllocationTable&&) = default;
  AllocationTable(const AllocationTable&) = delete;
  AllocationTable& operator=(const AllocationTable&) = delete;

  const std::string& protocol_id() const { return protocol_id_; }
  /// AllocationTableSha256 of the imported table.
  const std::string& sha256() const { return sha256_; }
  /// Rows of `stratum` revealed so far.
  int RevealedCount(const std::string& stratum) const;

  /// Reveals the next row of `stratum`.
  /// @throws AllocationError if the stratum is unknown or has no rows left.
  RevealedAllocation RevealNext(const std::string& stratum);

 private:
  struct Stratum {
    std::vector<std::string> groups;  // In position order.
    std::size_t revealed = 0;
  };
  AllocationTable() = default;

  std::string protocol_id_;
  std::string sha256_;
  std::map<std::string, Stratum> strata_;
};

}  // namespace hsc::protocols
