// avsctl: the user's command line to an avs-server (DESIGN.md §1, §7).
//
//   avsctl [--server HOST:PORT] [--token T] health
//   avsctl robots list
//   avsctl robots stop ROBOT
//   avsctl robots goto ROBOT X Y [X Y ...] [--speed MPS]   (a path through map-frame points)
//   avsctl search start --robot ROBOT --target LABEL [--method M] [--timeout S]
//                       [--map-mode known --map NAME --start-pose X,Y,YAW [--start-tolerance M,RAD]]
//   avsctl search watch SEARCH_ID [--from N]
//   avsctl search get SEARCH_ID
//   avsctl search cancel SEARCH_ID
//   avsctl map get --robot ROBOT
//   avsctl map svg FILE --robot ROBOT
//   avsctl map grid OUT_PREFIX --robot ROBOT           (OUT_PREFIX.pgm + OUT_PREFIX.yaml, map_server format)
//   avsctl map octomap FILE.bt --robot ROBOT [--room N] (a room's OctoMap, or the whole map without --room)
//   avsctl map save ROBOT NAME [--overwrite]           (the robot's map, for known-map searches; server --maps-dir)
//   avsctl map list                                    (the server's saved maps)
//
// Exit codes: 0 ok, 2 bad usage, 3 server unreachable, 4 request rejected.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "avs/v1/search.grpc.pb.h"
#include "google/protobuf/util/json_util.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "offboard/service/search_service.h"
#include "offboard/world_model/place_map_svg.h"
#include "onboard/common/flags.h"

namespace {

constexpr int kOk = 0, kUsage = 2, kUnreachable = 3, kRejected = 4;

struct Options {
  std::string server = "127.0.0.1:50051";
  std::string token, token_file, tls_ca;
  double timeout_s = 5;
  bool json = false;
  std::string robot, target, method = "informed", map_mode, map, start_pose, start_tolerance;
  bool overwrite = false;
  double search_timeout_s = 0;
  int64_t from = 1;
  double speed_mps = 0.4;
  int64_t room = 0;
};

int StatusExit(const grpc::Status& status, const std::string& what) {
  std::cerr << "avsctl: " << what << ": " << status.error_message() << " (" << static_cast<int>(status.error_code())
            << ")\n";
  if (status.error_code() == grpc::StatusCode::UNAVAILABLE) {
    return kUnreachable;
  }
  return kRejected;
}

std::string Json(const google::protobuf::Message& m) {
  std::string out;
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  (void)google::protobuf::util::MessageToJsonString(m, &out, options);
  return out;
}

void PrepareContext(grpc::ClientContext* context, const Options& o, bool streaming) {
  if (!o.token.empty()) context->AddMetadata("authorization", "Bearer " + o.token);
  if (!streaming) {
    context->set_deadline(std::chrono::system_clock::now() +
                          std::chrono::milliseconds(static_cast<int64_t>(o.timeout_s * 1000)));
  }
}

std::string StateName(avs::v1::SearchState s) {
  const std::string name = avs::v1::SearchState_Name(s);
  const std::string prefix = "SEARCH_STATE_";
  return name.rfind(prefix, 0) == 0 ? name.substr(prefix.size()) : name;
}

void PrintSearch(const avs::v1::Search& s, bool json) {
  if (json) {
    std::cout << Json(s) << "\n";
    return;
  }
  std::cout << s.search_id() << "  robot=" << s.robot_id() << "  target=" << s.target_label()
            << "  state=" << StateName(s.state()) << "  decisions=" << s.decisions() << "  views=" << s.views()
            << "  trajectory_m=" << s.trajectory_m() << "\n";
}

void PrintEvent(const avs::v1::SearchEvent& e, bool json) {
  if (json) {
    std::cout << Json(e) << std::endl;
    return;
  }
  std::cout << "#" << e.sequence() << " ";
  switch (e.event_case()) {
    case avs::v1::SearchEvent::kState: std::cout << "state " << StateName(e.state()); break;
    case avs::v1::SearchEvent::kDecision: {
      std::cout << "decision (" << e.decision().trigger() << ")";
      for (const auto& step : e.decision().plan().steps()) std::cout << "\n    " << step.text();
      break;
    }
    case avs::v1::SearchEvent::kAction: {
      const avs::v1::ActionEvent& a = e.action();
      std::cout << "action " << avs::v1::ActionType_Name(a.action()) << " subject=" << a.subject_id();
      if (a.command_id() != 0) std::cout << " command=" << a.command_id();
      std::cout << (a.outcome() == avs::v1::COMMAND_OUTCOME_UNSPECIFIED ? " started"
                                                                     : " " + avs::v1::CommandOutcome_Name(a.outcome()));
      break;
    }
    case avs::v1::SearchEvent::kDetection:
      std::cout << absl::StrFormat("detection %s confidence=%.2f at (%.2f, %.2f, %.2f) %s view=%d",
                                   e.detection().label(), e.detection().confidence(), e.detection().position().x(),
                                   e.detection().position().y(), e.detection().position().z(),
                                   e.detection().header().frame_id(), e.detection().view_id());
      break;
    case avs::v1::SearchEvent::kBeliefs: {
      std::cout << "beliefs: " << e.beliefs().rooms_size() << " rooms, " << e.beliefs().placeholders_size()
                << " placeholders";
      for (const auto& r : e.beliefs().rooms()) {
        const avs::v1::CategoryProbability* best = nullptr;
        for (const auto& c : r.category()) {
          if (best == nullptr || c.probability() > best->probability()) best = &c;
        }
        if (best != nullptr) std::cout << absl::StrFormat("; room %d %s %.2f", r.id(), best->category(), best->probability());
      }
      break;
    }
    default: std::cout << "(unknown event)"; break;
  }
  std::cout << std::endl;
}

grpc::Status GetPlaceMap(avs::v1::SearchService::Stub* search, const Options& o,
                         avs::v1::GetPlaceMapResponse* response) {
  grpc::ClientContext context;
  PrepareContext(&context, o, false);
  avs::v1::GetPlaceMapRequest request;
  request.set_robot_id(o.robot);
  return search->GetPlaceMap(&context, request, response);
}

// Writes `bytes` to `path`; on failure says so on stderr and returns false.
// "A,B[,C]" as `n` finite numbers; false if it is not that.
bool ParseNumbers(const std::string& text, size_t n, std::vector<double>* out) {
  out->clear();
  for (absl::string_view part : absl::StrSplit(text, ',')) {
    double v = 0;
    if (!absl::SimpleAtod(part, &v) || !std::isfinite(v)) return false;
    out->push_back(v);
  }
  return out->size() == n;
}

std::string Seconds(const google::protobuf::Timestamp& t) {
  return t.seconds() == 0 && t.nanos() == 0 ? "-" : absl::StrFormat("%.3f", t.seconds() + 1e-9 * t.nanos());
}

bool WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::cerr << "avsctl: cannot write '" << path << "'\n";
    return false;
  }
  return true;
}

int Run(int argc, char** argv) {
  Options o;
  avs::common::FlagParser flags("avsctl", "avsctl [flags] COMMAND [ARGS]",
                                "Commands:\n"
                                "  health                      server health (grpc.health.v1)\n"
                                "  robots list                 connected robots\n"
                                "  robots stop ROBOT           send Stop to a robot\n"
                                "  robots goto ROBOT X Y [X Y ...]  drive through map-frame points (m) [--speed MPS]\n"
                                "  search start --robot R --target LABEL [--method M] [--timeout S]\n"
                                "               [--map-mode known --map NAME --start-pose X,Y,YAW [--start-tolerance M,RAD]]\n"
                                "                              known map: start from a saved map; the robot stands at X,Y,YAW\n"
                                "                              (m, m, rad) in that map's frame (as ROS's initial pose)\n"
                                "  search watch SEARCH_ID [--from N]\n"
                                "  search get SEARCH_ID\n"
                                "  search cancel SEARCH_ID\n"
                                "  map get --robot R           the robot's place map: rooms, doors, placeholders (--json: all)\n"
                                "  map svg FILE --robot R      draw it: places as pies of room categories (the paper's Fig. 2) over the\n"
                                "                              grid, with the robot's path (Fig. 11)\n"
                                "  map grid OUT_PREFIX --robot R   occupancy grid as OUT_PREFIX.pgm + OUT_PREFIX.yaml (map_server)\n"
                                "  map octomap FILE.bt --robot R [--room N]  a room's OctoMap (default: the whole map) as .bt\n"
                                "  map save ROBOT NAME [--overwrite]  save the robot's map on the server (its --maps-dir) as NAME\n"
                                "  map list                    the server's saved maps\n"
                                "Exit codes: 0 ok, 2 bad usage, 3 server unreachable, 4 request rejected.");
  flags.AddString("server", &o.server, "server address host:port");
  flags.AddString("token", &o.token, "bearer token for SearchService");
  flags.AddString("token-file", &o.token_file, "file holding the bearer token");
  flags.AddString("tls-ca", &o.tls_ca, "PEM CA certificate: connect with TLS and verify the server against it");
  flags.AddDouble("call-timeout", &o.timeout_s, "deadline for unary calls, seconds");
  flags.AddBool("json", &o.json, "print results as JSON");
  flags.AddString("robot", &o.robot, "robot id (search start, map get)");
  flags.AddString("target", &o.target, "object label to search for (search start)");
  flags.AddString("method", &o.method, "informed | uninformed | frontier (search start)");
  flags.AddString("map-mode", &o.map_mode, "unknown | known (search start; default: known with --map, else unknown)");
  flags.AddString("map", &o.map, "name of a saved map (search start --map-mode known)");
  flags.AddString("start-pose", &o.start_pose, "X,Y,YAW: the robot's pose in the saved map's frame, m and rad (search "
                                               "start --map-mode known)");
  flags.AddString("start-tolerance", &o.start_tolerance,
                  "M,RAD: how far --start-pose may be off (default: the server's, 1 m and 0.5 rad)");
  flags.AddBool("overwrite", &o.overwrite, "replace a saved map of the same name (map save)");
  flags.AddDouble("timeout", &o.search_timeout_s, "search time limit, seconds, 0 = none (search start)");
  flags.AddDouble("speed", &o.speed_mps, "top speed, m/s (robots goto)");
  flags.AddInt("from", &o.from, "first event sequence number (search watch)");
  flags.AddInt("room", &o.room, "room id from 'map get', 0 = the whole map (map octomap)");
  int exit_code = 0;
  if (!flags.Parse(argc, argv, &exit_code)) return exit_code;
  const std::vector<std::string>& args = flags.positional();
  auto usage = [&](const std::string& message) {
    std::cerr << "avsctl: " << message << "\n(run 'avsctl --help' for usage)\n";
    return kUsage;
  };
  if (args.empty()) return usage("missing command");
  if (o.timeout_s <= 0) return usage("--call-timeout must be > 0");
  if (!o.token_file.empty()) {
    std::ifstream in(o.token_file);
    if (!in) return usage("cannot read --token-file '" + o.token_file + "'");
    std::stringstream text;
    text << in.rdbuf();
    o.token = std::string(absl::StripAsciiWhitespace(text.str()));
  }

  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (!o.tls_ca.empty()) {
    std::ifstream in(o.tls_ca);
    if (!in) return usage("cannot read --tls-ca '" + o.tls_ca + "'");
    std::stringstream pem;
    pem << in.rdbuf();
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = pem.str();
    credentials = grpc::SslCredentials(ssl);
  }
  auto channel = grpc::CreateChannel(o.server, credentials);
  if (!channel->WaitForConnected(std::chrono::system_clock::now() +
                                 std::chrono::milliseconds(static_cast<int64_t>(o.timeout_s * 1000)))) {
    std::cerr << "avsctl: cannot reach server at " << o.server << "\n";
    return kUnreachable;
  }
  auto search = avs::v1::SearchService::NewStub(channel);
  const std::string& command = args[0];
  const std::string sub = args.size() > 1 ? args[1] : "";

  if (command == "health") {
    if (args.size() > 1) return usage("health takes no arguments");
    auto health = grpc::health::v1::Health::NewStub(channel);
    grpc::ClientContext context;
    PrepareContext(&context, o, false);
    grpc::health::v1::HealthCheckRequest request;
    grpc::health::v1::HealthCheckResponse response;
    grpc::Status status = health->Check(&context, request, &response);
    if (!status.ok()) return StatusExit(status, "health");
    std::cout << grpc::health::v1::HealthCheckResponse::ServingStatus_Name(response.status()) << "\n";
    return response.status() == grpc::health::v1::HealthCheckResponse::SERVING ? kOk : 1;
  }
  if (command == "robots" && sub == "list" && args.size() == 2) {
    grpc::ClientContext context;
    PrepareContext(&context, o, false);
    avs::v1::ListRobotsResponse response;
    grpc::Status status = search->ListRobots(&context, avs::v1::ListRobotsRequest(), &response);
    if (!status.ok()) return StatusExit(status, "robots list");
    if (o.json) {
      std::cout << Json(response) << "\n";
      return kOk;
    }
    if (response.robots().empty()) std::cout << "(no robots)\n";
    for (const auto& r : response.robots()) {
      std::cout << r.robot_id() << "  " << (r.connected() ? "connected" : "disconnected")
                << "  hardware=" << r.hello().hardware() << "  telemetry=" << r.telemetry_received()
                << "  pose_odom=(" << absl::StrFormat("%.2f m, %.2f m, %.2f rad", r.pose_odom().x(), r.pose_odom().y(),
                                                      r.pose_odom().yaw())
                << ")  connections=" << r.connections() << "  rejected=" << r.rejected_messages()
                << (r.active_search_id().empty() ? "" : "  search=" + r.active_search_id()) << "\n";
    }
    return kOk;
  }
  auto send_command = [&](const std::string& robot, const avs::v1::Command& command, const std::string& what) {
    grpc::ClientContext context;
    PrepareContext(&context, o, false);
    avs::v1::SendCommandRequest request;
    request.set_robot_id(robot);
    *request.mutable_command() = command;
    avs::v1::SendCommandResponse response;
    grpc::Status status = search->SendCommand(&context, request, &response);
    if (!status.ok()) return StatusExit(status, what);
    std::cout << "command " << response.ack().command_id() << ": "
              << avs::v1::AckStatus_Name(response.ack().status()) << "\n";
    return response.ack().status() == avs::v1::ACK_STATUS_ACCEPTED ? kOk : kRejected;
  };
  if (command == "robots" && sub == "stop" && args.size() == 3) {
    avs::v1::Command stop;
    stop.mutable_stop();
    return send_command(args[2], stop, "robots stop");
  }
  if (command == "robots" && sub == "goto" && args.size() >= 5 && args.size() % 2 == 1) {
    avs::v1::Command follow;
    for (size_t i = 3; i + 1 < args.size(); i += 2) {
      double x = 0, y = 0;
      if (!absl::SimpleAtod(args[i], &x) || !absl::SimpleAtod(args[i + 1], &y) || !std::isfinite(x) ||
          !std::isfinite(y)) {
        return usage("robots goto needs finite X and Y in metres");
      }
      auto* waypoint = follow.mutable_follow_path()->add_waypoints();
      waypoint->set_x(x);
      waypoint->set_y(y);
    }
    if (!(o.speed_mps > 0)) return usage("--speed must be > 0");
    follow.mutable_follow_path()->set_max_speed_mps(o.speed_mps);
    return send_command(args[2], follow, "robots goto");
  }
  if (command == "search" && sub == "start" && args.size() == 2) {
    if (o.robot.empty() || o.target.empty()) return usage("search start needs --robot and --target");
    avs::v1::StartSearchRequest request;
    request.set_robot_id(o.robot);
    request.set_target_label(o.target);
    if (o.method == "informed") request.set_method(avs::v1::SEARCH_METHOD_INFORMED);
    else if (o.method == "uninformed") request.set_method(avs::v1::SEARCH_METHOD_UNINFORMED);
    else if (o.method == "frontier") request.set_method(avs::v1::SEARCH_METHOD_FRONTIER);
    else return usage("--method must be informed, uninformed or frontier");
    if (o.map_mode.empty() && (o.map == "known" || o.map == "unknown")) {
      return usage("--map names a saved map; the map mode is --map-mode " + o.map);
    }
    const std::string mode = !o.map_mode.empty() ? o.map_mode : o.map.empty() ? "unknown" : "known";
    if (mode == "unknown") {
      if (!o.map.empty() || !o.start_pose.empty() || !o.start_tolerance.empty()) {
        return usage("--map, --start-pose and --start-tolerance are for --map-mode known");
      }
      request.set_map_mode(avs::v1::MAP_MODE_UNKNOWN);
    } else if (mode == "known") {
      request.set_map_mode(avs::v1::MAP_MODE_KNOWN);
      if (o.map.empty()) return usage("--map-mode known needs --map NAME (a map saved with 'avsctl map save')");
      if (!avs::offboard::service::IsValidMapName(o.map)) {
        return usage(avs::offboard::service::MapNameRule("--map"));
      }
      if (o.start_pose.empty()) {
        return usage("--map-mode known needs --start-pose X,Y,YAW: where the robot stands in the saved map's frame "
                     "(metres, metres, radians)");
      }
      std::vector<double> v;
      if (!ParseNumbers(o.start_pose, 3, &v)) {
        return usage("--start-pose must be X,Y,YAW: three finite numbers (metres, metres, radians), got '" +
                     o.start_pose + "'");
      }
      request.set_known_map(o.map);
      request.mutable_start_pose_map()->set_x(v[0]);
      request.mutable_start_pose_map()->set_y(v[1]);
      request.mutable_start_pose_map()->set_yaw(v[2]);
      if (!o.start_tolerance.empty()) {
        if (!ParseNumbers(o.start_tolerance, 2, &v) || v[0] <= 0 || v[0] > 5 || v[1] <= 0 || v[1] > M_PI) {
          return usage("--start-tolerance must be M,RAD with 0 < M <= 5 metres and 0 < RAD <= pi radians, got '" +
                       o.start_tolerance + "'");
        }
        request.set_start_tolerance_m(v[0]);
        request.set_start_tolerance_rad(v[1]);
      }
    } else {
      return usage("--map-mode must be unknown or known");
    }
    if (o.search_timeout_s < 0) return usage("--timeout must be >= 0");
    request.set_timeout_s(o.search_timeout_s);
    grpc::ClientContext context;
    PrepareContext(&context, o, false);
    avs::v1::StartSearchResponse response;
    grpc::Status status = search->StartSearch(&context, request, &response);
    if (!status.ok()) return StatusExit(status, "search start");
    if (o.json) PrintSearch(response.search(), true);
    else std::cout << response.search().search_id() << "\n";
    return kOk;
  }
  if (command == "search" && (sub == "get" || sub == "cancel") && args.size() == 3) {
    grpc::ClientContext context;
    PrepareContext(&context, o, false);
    grpc::Status status;
    avs::v1::Search result;
    if (sub == "get") {
      avs::v1::GetSearchRequest request;
      request.set_search_id(args[2]);
      avs::v1::GetSearchResponse response;
      status = search->GetSearch(&context, request, &response);
      result = response.search();
    } else {
      avs::v1::CancelSearchRequest request;
      request.set_search_id(args[2]);
      avs::v1::CancelSearchResponse response;
      status = search->CancelSearch(&context, request, &response);
      result = response.search();
    }
    if (!status.ok()) return StatusExit(status, "search " + sub);
    PrintSearch(result, o.json);
    return kOk;
  }
  if (command == "search" && sub == "watch" && args.size() == 3) {
    if (o.from < 1) return usage("--from must be >= 1");
    grpc::ClientContext context;
    PrepareContext(&context, o, true);
    avs::v1::WatchSearchRequest request;
    request.set_search_id(args[2]);
    request.set_from_sequence(static_cast<uint64_t>(o.from));
    auto reader = search->WatchSearch(&context, request);
    avs::v1::WatchSearchResponse response;
    while (reader->Read(&response)) PrintEvent(response.event(), o.json);
    grpc::Status status = reader->Finish();
    if (!status.ok()) return StatusExit(status, "search watch");
    return kOk;
  }
  if (command == "map" && sub == "get" && args.size() == 2) {
    if (o.robot.empty()) return usage("map get needs --robot");
    avs::v1::GetPlaceMapResponse response;
    grpc::Status status = GetPlaceMap(search.get(), o, &response);
    if (!status.ok()) return StatusExit(status, "map get");
    const avs::v1::PlaceMap& map = response.place_map();
    if (o.json) {
      std::cout << Json(map) << "\n";
      return kOk;
    }
    // A summary: rooms with their most likely categories, doors, placeholders.
    std::cout << "place map rev " << map.revision() << ": " << map.places_size() << " places, " << map.rooms_size()
              << " rooms, " << map.doors_size() << " doors, " << map.placeholders_size() << " placeholders\n";
    auto top = [](const google::protobuf::RepeatedPtrField<avs::v1::CategoryProbability>& c) {
      std::vector<std::pair<double, std::string>> sorted;
      for (const auto& e : c) sorted.push_back({e.probability(), e.category()});
      std::sort(sorted.rbegin(), sorted.rend());
      std::string out;
      for (size_t i = 0; i < sorted.size() && i < 3; ++i) {
        out += absl::StrFormat("%s%s %.2f", i ? ", " : "", sorted[i].second, sorted[i].first);
      }
      return out;
    };
    for (const auto& r : map.rooms()) {
      std::cout << "  room " << r.id() << " (" << r.place_ids_size() << " places): " << top(r.category()) << "\n";
    }
    for (const auto& d : map.doors()) {
      std::cout << absl::StrFormat("  door %d at (%.2f, %.2f) width %.2f m p(door) %.2f\n", d.id(), d.pose().x(),
                                   d.pose().y(), d.width_m(), d.probability());
    }
    for (const auto& h : map.placeholders()) {
      std::cout << absl::StrFormat("  placeholder %d at (%.2f, %.2f): p(door) %.2f p(open) %.2f p(new room) %.2f -> ",
                                   h.id(), h.pose().x(), h.pose().y(), h.door_probability(),
                                   h.open_space_probability(), h.new_room_probability())
                << top(h.new_room_category()) << "\n";
    }
    return kOk;
  }
  if (command == "map" && sub == "svg" && args.size() == 3) {
    if (o.robot.empty()) return usage("map svg needs --robot");
    avs::v1::GetPlaceMapResponse response;
    grpc::Status status = GetPlaceMap(search.get(), o, &response);
    if (!status.ok()) return StatusExit(status, "map svg");
    // The robot's occupancy grid as the floor plan under it, when it has one yet.
    grpc::ClientContext grid_context;
    PrepareContext(&grid_context, o, false);
    avs::v1::GetOccupancyGridRequest grid_request;
    grid_request.set_robot_id(o.robot);
    avs::v1::GetOccupancyGridResponse grid;
    const bool have_grid = search->GetOccupancyGrid(&grid_context, grid_request, &grid).ok();
    std::ofstream out(args[2]);
    out << avs::offboard::world_model::PlaceMapToSvg(response.place_map(), {}, have_grid ? &grid.grid() : nullptr);
    if (!out) {
      std::cerr << "avsctl: cannot write '" << args[2] << "'\n";
      return 1;
    }
    std::cout << "wrote " << args[2] << "\n";
    return kOk;
  }
  if (command == "map" && sub == "grid" && args.size() == 3) {
    if (o.robot.empty()) return usage("map grid needs --robot");
    const std::string& prefix = args[2];
    const std::string image_name = std::filesystem::path(prefix + ".pgm").filename().string();
    avs::v1::GetOccupancyGridRequest request;
    request.set_robot_id(o.robot);
    request.set_image_name(image_name);
    grpc::ClientContext context;
    PrepareContext(&context, o, false);
    avs::v1::GetOccupancyGridResponse response;
    grpc::Status status = search->GetOccupancyGrid(&context, request, &response);
    if (!status.ok()) return StatusExit(status, "map grid");
    for (const auto& [path, bytes] : {std::pair{prefix + ".pgm", &response.pgm()},
                                      std::pair{prefix + ".yaml", &response.yaml()}}) {
      if (!WriteFile(path, *bytes)) return 1;
    }
    std::cout << absl::StrFormat("wrote %s.pgm and %s.yaml (%d x %d cells of %.3f m)\n", prefix, prefix,
                                 response.grid().width(), response.grid().height(), response.grid().resolution_m());
    return kOk;
  }
  if (command == "map" && sub == "octomap" && args.size() == 3) {
    if (o.robot.empty()) return usage("map octomap needs --robot");
    if (o.room < 0) return usage("--room must be >= 0 (0: the whole map)");
    avs::v1::GetOctoMapRequest request;
    request.set_robot_id(o.robot);
    request.set_room_id(static_cast<uint64_t>(o.room));
    grpc::ClientContext context;
    PrepareContext(&context, o, false);
    avs::v1::GetOctoMapResponse response;
    grpc::Status status = search->GetOctoMap(&context, request, &response);
    if (!status.ok()) return StatusExit(status, "map octomap");
    if (!WriteFile(args[2], response.octomap_binary())) return 1;
    std::cout << absl::StrFormat("wrote %s (%s, %.2f m cells: %d occupied, %d free)\n", args[2],
                                 o.room == 0 ? std::string("whole map") : absl::StrCat("room ", o.room),
                                 response.resolution_m(), response.occupied_cells(), response.free_cells());
    return kOk;
  }
  if (command == "map" && sub == "save" && args.size() == 4) {
    avs::v1::SaveMapRequest request;
    request.set_robot_id(args[2]);
    request.set_name(args[3]);
    request.set_overwrite(o.overwrite);
    if (!avs::offboard::service::IsValidMapName(request.name())) {
      return usage(avs::offboard::service::MapNameRule("NAME"));
    }
    grpc::ClientContext context;
    PrepareContext(&context, o, false);
    avs::v1::SaveMapResponse response;
    grpc::Status status = search->SaveMap(&context, request, &response);
    if (!status.ok()) return StatusExit(status, "map save");
    if (o.json) {
      std::cout << Json(response) << "\n";
      return kOk;
    }
    std::cout << absl::StrFormat(
        "%s map '%s' in %s: %d places, %d rooms, %d doors, grid %d x %d cells of %.3f m, %d OctoMap leaves, %d bytes\n",
        response.replaced() ? "replaced" : "saved", response.name(), response.path(), response.places(),
        response.rooms(), response.doors(), response.grid_width(), response.grid_height(),
        response.grid_resolution_m(), response.octomap_leaves(), response.total_bytes());
    for (const auto& f : response.files()) std::cout << absl::StrFormat("  %-16s %10d bytes\n", f.name(), f.size_bytes());
    if (response.has_robot_pose_map()) {
      const avs::v1::Pose2D& p = response.robot_pose_map();
      std::cout << absl::StrFormat("robot at (%.2f, %.2f, %.2f) in the map; to start there: --map %s --start-pose "
                                   "%.3f,%.3f,%.3f\n",
                                   p.x(), p.y(), p.yaw(), response.name(), p.x(), p.y(), p.yaw());
    }
    return kOk;
  }
  if (command == "map" && sub == "list" && args.size() == 2) {
    grpc::ClientContext context;
    PrepareContext(&context, o, false);
    avs::v1::ListMapsResponse response;
    grpc::Status status = search->ListMaps(&context, avs::v1::ListMapsRequest(), &response);
    if (!status.ok()) return StatusExit(status, "map list");
    if (o.json) {
      std::cout << Json(response) << "\n";
      return kOk;
    }
    if (response.maps().empty()) std::cout << "(no saved maps)\n";
    for (const auto& m : response.maps()) {
      std::cout << absl::StrFormat("%s  %d bytes  saved at robot time %s", m.name(), m.total_bytes(),
                                   Seconds(m.header().stamp()));
      if (m.has_robot_pose_map()) {
        std::cout << absl::StrFormat("  robot at (%.2f, %.2f, %.2f)", m.robot_pose_map().x(), m.robot_pose_map().y(),
                                     m.robot_pose_map().yaw());
      }
      if (!m.error().empty()) std::cout << "  UNREADABLE: " << m.error();
      std::cout << "\n";
    }
    return kOk;
  }
  return usage("unknown command '" + command + (sub.empty() ? "" : " " + sub) + "' or wrong arguments");
}

}  // namespace

int main(int argc, char** argv) { return Run(argc, argv); }
