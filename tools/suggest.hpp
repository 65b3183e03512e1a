// "Did you mean": the known word closest to a misspelt one, for unknown options and subcommands.
#pragma once
#include <string>
#include <vector>

namespace ivmesh::cli {

// The candidate nearest to `word` by edit distance (insert, delete, substitute, swap two neighbours),
// or a candidate that starts with `word`; "" when none is near enough to be a likely typo.
std::string closest_word(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace ivmesh::cli
