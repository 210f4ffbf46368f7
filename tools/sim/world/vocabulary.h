// The simulator's closed vocabularies, in one place: room categories (with their
// default appearance), furniture types (with the body model that the laser and the
// robot collide with, and the support surfaces objects can stand on) and object
// labels (with their physical size). World files name these by their
// `snake_case` names; anything else is an error when a world is loaded.
//
// Frames: furniture and objects have a body frame at the centre of their
// footprint on the floor (objects: at the centre of their bottom face), x along
// their width, y along their depth, z up. Their *front* (a desk's user side, a
// shelf's open side, a chair's seat, a monitor's screen) faces local -y, so yaw 0
// puts the back against a wall on the +y side.
//
// Invariants: every enumerator has exactly one entry in its table; names are
// unique; sizes are positive. The tables are constant and thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

namespace avs::sim {

// ---- Rooms -----------------------------------------------------------------

enum class RoomCategory : uint8_t {
  kCorridor,
  kOffice,
  kKitchen,
  kMeetingRoom,
  kPrinterRoom,
  kRestroom,
  kStorage,
};

enum class FloorPattern : uint8_t { kPlain, kTiles, kCarpet, kWood };

// How a room looks to the camera renderer. Colours are sRGB, 0..255.
struct Appearance {
  std::array<int, 3> wall_rgb{200, 200, 200};
  std::array<int, 3> floor_rgb{150, 150, 150};
  FloorPattern floor_pattern = FloorPattern::kPlain;
  friend bool operator==(const Appearance&, const Appearance&) = default;
};

struct RoomCategoryInfo {
  RoomCategory category;
  std::string_view name;
  Appearance default_appearance;
  std::string_view description;
};

// ---- Furniture -------------------------------------------------------------

enum class FurnitureType : uint8_t {
  kDesk,
  kTable,
  kCounter,
  kShelf,
  kBookcase,
  kCabinet,
  kChair,
  kSofa,
};

// What part of a piece of furniture is solid, i.e. what the laser and the robot
// hit. See FurnitureSolids() in world.h for the exact boxes.
enum class FurnitureBody : uint8_t {
  kSolid,   // one box from the floor to size_z (counters, cabinets, shelves, sofas)
  kLegged,  // four legs at the corners and a top slab (desks, tables)
  kChair,   // four legs, a seat at kChairSeatHeightM and a backrest on the +y edge
};

struct FurnitureTypeInfo {
  FurnitureType type;
  std::string_view name;
  FurnitureBody body;
  // The top face (at size_z) is a support surface if true and size_z is at most
  // kMaxTopSupportHeightM.
  bool top_supports;
  // Inner shelf boards every `shelf_pitch_m` starting at `first_shelf_z_m`
  // (0 = no inner boards).
  double shelf_pitch_m;
  double first_shelf_z_m;
  std::string_view description;
};

inline constexpr double kLegSizeM = 0.05;            // square legs, set in by kLegInsetM
inline constexpr double kLegInsetM = 0.03;
inline constexpr double kTopThicknessM = 0.03;       // desk and table tops
inline constexpr double kChairSeatHeightM = 0.45;
inline constexpr double kChairSeatThicknessM = 0.05;
inline constexpr double kChairBackrestDepthM = 0.05;
inline constexpr double kShelfBoardThicknessM = 0.02;
inline constexpr double kMinShelfClearanceM = 0.15;  // a board needs this much room above
inline constexpr double kMaxTopSupportHeightM = 1.6; // tops above this are out of reach/sight
inline constexpr double kSupportMarginM = 0.02;      // support surfaces are inset by this

// ---- Objects ---------------------------------------------------------------

enum class ObjectLabel : uint8_t {
  // Search targets (placed per trial by the benchmark, DESIGN.md §8).
  kCerealBox,
  kStapler,
  kMug,
  // Landmarks and distractors (placed by world files).
  kMonitor,
  kKeyboard,
  kLaptop,
  kTelephone,
  kCoffeeMachine,
  kKettle,
  kFridge,
  kMicrowave,
  kSink,
  kWhiteboard,
  kProjector,
  kPrinter,
  kBook,
  kBinder,
  kPlant,
  kTrashBin,
  kToilet,
  kCardboardBox,
};

struct ObjectLabelInfo {
  ObjectLabel label;
  std::string_view name;
  // Physical extent in the object frame: width (x), depth (y), height (z), metres.
  std::array<double, 3> size_m;
  bool is_target;
  std::string_view description;
};

// ---- Lookup ----------------------------------------------------------------

std::span<const RoomCategoryInfo> AllRoomCategories();
std::span<const FurnitureTypeInfo> AllFurnitureTypes();
std::span<const ObjectLabelInfo> AllObjectLabels();

const RoomCategoryInfo& Info(RoomCategory category);
const FurnitureTypeInfo& Info(FurnitureType type);
const ObjectLabelInfo& Info(ObjectLabel label);

std::string_view Name(RoomCategory category);
std::string_view Name(FurnitureType type);
std::string_view Name(ObjectLabel label);
std::string_view Name(FloorPattern pattern);

std::optional<RoomCategory> ParseRoomCategory(std::string_view name);
std::optional<FurnitureType> ParseFurnitureType(std::string_view name);
std::optional<ObjectLabel> ParseObjectLabel(std::string_view name);

// (name, value) pairs in declaration order, for ConfigReader::Enum.
std::vector<std::pair<std::string_view, RoomCategory>> RoomCategoryChoices();
std::vector<std::pair<std::string_view, FurnitureType>> FurnitureTypeChoices();
std::vector<std::pair<std::string_view, ObjectLabel>> ObjectLabelChoices();
std::vector<std::pair<std::string_view, FloorPattern>> FloorPatternChoices();

}  // namespace avs::sim
