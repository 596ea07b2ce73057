#pragma once
/// @file xml_limits.hpp
/// Bounded XML reading for robot descriptions (URDF; SRDF and other XML formats should read
/// through the same functions). TinyXML and tinyxml2 descend one stack frame per nesting level
/// (100,000 nested elements crash a parser; 20,000 take seconds), so the text is checked by a
/// cheap scan before any parser sees it: its size, and the nesting depth of its elements.

#include <cstdint>
#include <string>
#include <string_view>

#include "robosched/planning/robot_model.hpp"

namespace robosched::planning {

/// What an XML robot description may be.
struct XmlLimits {
  std::uint64_t max_file_bytes = 4ULL * 1024 * 1024;  ///< 4 MiB; real URDFs are tens of kB.
  int max_depth = 64;              ///< Element nesting; URDF and SRDF need about 6.
  const char* kind = "URDF file";  ///< For messages.
};

/// Reads an XML file within `limits` (its size refused before it is read) and checks it with
/// CheckXmlLimits. Throws RobotModelError naming the file (and the line) and the limit.
std::string ReadXmlFile(const std::string& path, const XmlLimits& limits = {});

/// Checks XML text against `limits` without parsing it: its size, and the depth of nested
/// elements (comments, CDATA, processing instructions, the DOCTYPE and quoted attribute values
/// are skipped). Malformed XML is left to the parser to report. Throws RobotModelError
/// "SOURCE:LINE: ..." with the limit.
void CheckXmlLimits(std::string_view xml, const std::string& source, const XmlLimits& limits = {});

}  // namespace robosched::planning
