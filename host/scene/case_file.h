// The TOML case file: reading, --set overrides and validation. cases/README.md documents every
// key; errors are InputError (exit code 2) with "file:line:column: dotted.key ...: what is wrong".
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "host/engine/config.h"

namespace odem {

// Pours the bed of a case's [prepare] when its bed_file does not exist yet; the reader calls it
// after [prepare] and before the particles, which may come from that file. The run layer passes
// prepare_bed (host/run/bed_preparation.h); without one, a missing bed file is an InputError.
using BedPreparer = std::function<void(const PrepareSpec&)>;

// Reads and validates a case file. `overrides` are "dotted.key=value" strings from `--set`
// (value in TOML syntax: simulation.dt=2e-7, output.dir="x", particles.0.velocity=[[0,0,-1]]),
// applied before validation. Relative paths in the case resolve against the case file's folder.
SimulationConfig load_case_file(const std::string& path,
                                const std::vector<std::string>& overrides = {},
                                const BedPreparer& prepare_bed = {});

// The same for case text held in memory; relative paths resolve against `base_dir` (left
// relative when it is empty); messages name `name_for_messages`, whose stem is the default case
// name.
SimulationConfig load_case_string(const std::string& toml_text, const std::string& base_dir,
                                  const std::string& name_for_messages = "<string>",
                                  const std::vector<std::string>& overrides = {},
                                  const BedPreparer& prepare_bed = {});

}  // namespace odem
