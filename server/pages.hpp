// The pages' files (server/pages/), embedded in the binary at build time by embed_pages.cmake.
#pragma once

#include <string_view>
#include <vector>

namespace shearbox::server {

struct PageAsset {
  std::string_view name;          // file name, e.g. "app.js"
  std::string_view content_type;  // from the extension
  std::string_view body;
};

const std::vector<PageAsset>& page_assets();

}  // namespace shearbox::server
