#pragma once
// The parameters of a request to `lfd serve` as its client wrote them (docs/api.md): a query
// string or a form body, "name=value" pairs joined by '&', each URL-decoded ('+' a space, %XX
// a byte). Parsed strictly: cpp-httplib's own parse (Request::params) drops a pair without a
// name and a repeated identical pair, keeps only the last part of "a=b=c", leaves a broken
// %-escape as it stands, and takes a repeated name as two values the handlers never look at —
// "scene=layers&scene=towers" was silently one of them, "scen=towers" silently nothing.

#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace lfd {

// Adds the pairs of `text` to `params`. ApiError (api_error.h) 400 naming the parameter for a
// name not in `allowed`, a name given twice (in `text` or already in `params`: the query and
// the form body are one set), a pair without a name, or a malformed %-escape; `where` (the
// request's path) names the request in messages. Empty pairs ("a=1&&b=2") carry nothing.
void ParseRequestParameters(std::string_view text, const std::vector<std::string>& allowed, std::string_view where,
                            std::map<std::string, std::string>* params);

// `text` URL-decoded: '+' a space, %XX the byte XX (two hex digits). False when a '%' is not
// followed by two hex digits.
bool DecodeUrlComponent(std::string_view text, std::string* decoded);

}  // namespace lfd
