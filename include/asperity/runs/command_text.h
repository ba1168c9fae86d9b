#pragma once
/// \file command_text.h
/// \brief What each command of the asperity CLI does, described once: the paragraph of its
/// --help (the options' lines come from the field tables, core/fields.h). The Python module's
/// docstrings may quote the same text.
/// Part of the runs layer, not of the paper's experiments (docs/design.md, "Layers").

#include <string_view>

namespace asperity::cli {

/// The description of `command` ("roughness", "experiment masking", ...), preformatted and
/// ending in a newline; empty for an unknown command.
std::string_view command_description(std::string_view command);

}  // namespace asperity::cli
