// Bearer-token check for SearchService calls (DESIGN.md §10). Done in the handlers:
// an AuthMetadataProcessor on insecure credentials would abort the process.
#pragma once

#include <string>

#include "grpcpp/server_context.h"

namespace avs::offboard::service {

// OK when `token` is empty (auth disabled) or the call carries metadata
// `authorization: Bearer <token>`; UNAUTHENTICATED otherwise. Constant-time compare.
grpc::Status CheckBearerToken(const grpc::ServerContext& context, const std::string& token);

}  // namespace avs::offboard::service
