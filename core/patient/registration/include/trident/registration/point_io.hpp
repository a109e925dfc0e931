#pragma once
// Point lists on disk: CSV, one point per line "x,y,z" (mm). The first non-blank line may be a
// header (skipped when none of its fields is a number); blank lines and '#' comments are skipped. Every
// bad line is a ConfigError naming "file:line" and what was found.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace trident::registration {

std::vector<Eigen::Vector3d> readPointsCsv(const std::filesystem::path& file);

// "x,y,z" (e.g. a --target value); `where` names the source in the error.
Eigen::Vector3d parsePoint(const std::string& text, const std::string& where);

}  // namespace trident::registration
