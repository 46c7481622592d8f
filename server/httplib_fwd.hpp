// The cpp-httplib types the service's headers name, declared so that only the sources that use
// them include <httplib.h>, a large header.
#pragma once

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib
