// Writing the particles to files: CSV (for a short script), legacy VTK and PLY (for ParaView).
// Particles are written in order of their stable id, so files of different frames line up.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "ParticleSet.h"

namespace sph {

enum class ExportFormat { Csv, Vtk, Ply };

std::optional<ExportFormat> parseExportFormat(const std::string& name);
const char* extension(ExportFormat f);

// The temporary name beside target that a file is written under and then renamed onto target,
// so that target is written whole or not at all: ".<name>.part-<pid>" in target's folder.
std::filesystem::path partialFileFor(const std::filesystem::path& target);

// Writes every particle: x,y,z,vx,vy,vz,density,pressure,kind (kind 0 fluid, 1 obstacle).
// Throws std::runtime_error naming the path if the file cannot be written.
void exportParticles(const std::string& path, ExportFormat format, const ParticleSet& particles,
                     double time);

}  // namespace sph
