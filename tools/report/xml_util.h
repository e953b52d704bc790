// Private helpers of the report writers: XML/HTML escaping and base64 (RFC 4648) for data URIs.
#pragma once

#include <string>
#include <vector>

namespace ao::report {

// Escapes & < > " ' for use in XML/HTML text and attribute values.
std::string XmlEscape(const std::string& text);

// Standard base64 alphabet with '=' padding (RFC 4648 §4).
std::string Base64(const std::vector<unsigned char>& bytes);

}  // namespace ao::report
