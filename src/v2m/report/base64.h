// Base64 (RFC 4648 §4, with padding): the model travels to the viewer inside
// a script (report/model.js), because a page opened from file:// may not
// fetch() a file beside it.
#pragma once

#include <string>
#include <string_view>

namespace v2m::report {

std::string Base64Encode(std::string_view bytes);

}  // namespace v2m::report
