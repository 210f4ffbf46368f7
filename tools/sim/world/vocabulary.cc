#include "tools/sim/world/vocabulary.h"

#include <cstdlib>

namespace avs::sim {
namespace {

using enum RoomCategory;
using enum FurnitureType;
using enum ObjectLabel;
using FP = FloorPattern;

constexpr RoomCategoryInfo kRoomCategories[] = {
    {kCorridor, "corridor", {{205, 205, 198}, {145, 145, 140}, FP::kTiles},
     "long, narrow circulation space connecting the other rooms"},
    {kOffice, "office", {{236, 231, 220}, {88, 98, 120}, FP::kCarpet},
     "one- or two-person office: desks, chairs, shelves, computers"},
    {kKitchen, "kitchen", {{242, 226, 172}, {204, 194, 172}, FP::kTiles},
     "pantry / kitchenette: counter, sink, fridge, coffee machine, a table"},
    {kMeetingRoom, "meeting_room", {{212, 222, 236}, {70, 72, 88}, FP::kCarpet},
     "a large table with chairs, a whiteboard and a projector"},
    {kPrinterRoom, "printer_room", {{222, 222, 222}, {160, 160, 158}, FP::kPlain},
     "printers and copiers, paper shelves"},
    {kRestroom, "restroom", {{246, 246, 246}, {182, 182, 192}, FP::kTiles},
     "toilets and sinks"},
    {kStorage, "storage", {{190, 180, 168}, {138, 134, 128}, FP::kPlain},
     "shelves and boxes"},
};

constexpr FurnitureTypeInfo kFurnitureTypes[] = {
    {kDesk, "desk", FurnitureBody::kLegged, true, 0.0, 0.0, "work desk; the top is a support surface"},
    {kTable, "table", FurnitureBody::kLegged, true, 0.0, 0.0,
     "dining or meeting table; the top is a support surface"},
    {kCounter, "counter", FurnitureBody::kSolid, true, 0.0, 0.0,
     "kitchen counter with cupboards below; the top is a support surface"},
    {kShelf, "shelf", FurnitureBody::kSolid, true, 0.40, 0.10,
     "open shelf unit; boards every 0.40 m and the top (if low enough) are support surfaces"},
    {kBookcase, "bookcase", FurnitureBody::kSolid, true, 0.36, 0.08,
     "bookcase; boards every 0.36 m and the top (if low enough) are support surfaces"},
    {kCabinet, "cabinet", FurnitureBody::kSolid, true, 0.0, 0.0,
     "closed cabinet or drawer unit; the top is a support surface"},
    {kChair, "chair", FurnitureBody::kChair, false, 0.0, 0.0, "chair; size_z is the backrest height"},
    {kSofa, "sofa", FurnitureBody::kSolid, false, 0.0, 0.0, "sofa or bench; modelled as a solid box"},
};

constexpr ObjectLabelInfo kObjectLabels[] = {
    {kCerealBox, "cereal_box", {0.19, 0.07, 0.29}, true, "search target: a cereal box"},
    {kStapler, "stapler", {0.16, 0.04, 0.06}, true, "search target: a desk stapler"},
    {kMug, "mug", {0.12, 0.085, 0.095}, true, "search target: a coffee mug (handle included)"},
    {kMonitor, "monitor", {0.54, 0.20, 0.42}, false, "24-inch computer monitor on its stand"},
    {kKeyboard, "keyboard", {0.44, 0.14, 0.03}, false, "computer keyboard"},
    {kLaptop, "laptop", {0.34, 0.24, 0.22}, false, "open laptop"},
    {kTelephone, "telephone", {0.20, 0.18, 0.10}, false, "desk telephone"},
    {kCoffeeMachine, "coffee_machine", {0.28, 0.40, 0.38}, false, "espresso / filter coffee machine"},
    {kKettle, "kettle", {0.22, 0.16, 0.25}, false, "electric kettle"},
    {kFridge, "fridge", {0.60, 0.65, 1.80}, false, "free-standing refrigerator; stands on the floor"},
    {kMicrowave, "microwave", {0.48, 0.38, 0.28}, false, "microwave oven"},
    {kSink, "sink", {0.80, 0.50, 0.25}, false,
     "sink set into a counter: its box is the basin rim and tap above the counter top"},
    {kWhiteboard, "whiteboard", {1.80, 0.03, 1.20}, false,
     "wall-mounted whiteboard; give a free position with z = bottom edge height"},
    {kProjector, "projector", {0.30, 0.24, 0.10}, false, "video projector"},
    {kPrinter, "printer", {0.55, 0.50, 0.45}, false, "office laser printer"},
    {kBook, "book", {0.04, 0.17, 0.24}, false, "a book standing upright"},
    {kBinder, "binder", {0.08, 0.29, 0.32}, false, "a ring binder standing upright"},
    {kPlant, "plant", {0.35, 0.35, 0.90}, false, "potted plant on the floor"},
    {kTrashBin, "trash_bin", {0.30, 0.30, 0.40}, false, "waste-paper bin"},
    {kToilet, "toilet", {0.40, 0.65, 0.78}, false, "toilet"},
    {kCardboardBox, "cardboard_box", {0.40, 0.30, 0.30}, false, "storage box"},
};

constexpr std::pair<std::string_view, FloorPattern> kFloorPatterns[] = {
    {"plain", FP::kPlain}, {"tiles", FP::kTiles}, {"carpet", FP::kCarpet}, {"wood", FP::kWood}};

template <typename Info, typename Enum, size_t N>
const Info& Find(const Info (&table)[N], Enum key, Enum Info::*member) {
  for (const Info& entry : table) {
    if (entry.*member == key) return entry;
  }
  std::abort();  // an enumerator without a table entry is a programming error
}

template <typename Info, typename Enum, size_t N>
std::optional<Enum> Lookup(const Info (&table)[N], std::string_view name, Enum Info::*member) {
  for (const Info& entry : table) {
    if (entry.name == name) return entry.*member;
  }
  return std::nullopt;
}

template <typename Info, typename Enum, size_t N>
std::vector<std::pair<std::string_view, Enum>> Choices(const Info (&table)[N], Enum Info::*member) {
  std::vector<std::pair<std::string_view, Enum>> out;
  out.reserve(N);
  for (const Info& entry : table) out.emplace_back(entry.name, entry.*member);
  return out;
}

}  // namespace

std::span<const RoomCategoryInfo> AllRoomCategories() { return kRoomCategories; }
std::span<const FurnitureTypeInfo> AllFurnitureTypes() { return kFurnitureTypes; }
std::span<const ObjectLabelInfo> AllObjectLabels() { return kObjectLabels; }

const RoomCategoryInfo& Info(RoomCategory category) { return Find(kRoomCategories, category, &RoomCategoryInfo::category); }
const FurnitureTypeInfo& Info(FurnitureType type) { return Find(kFurnitureTypes, type, &FurnitureTypeInfo::type); }
const ObjectLabelInfo& Info(ObjectLabel label) { return Find(kObjectLabels, label, &ObjectLabelInfo::label); }

std::string_view Name(RoomCategory category) { return Info(category).name; }
std::string_view Name(FurnitureType type) { return Info(type).name; }
std::string_view Name(ObjectLabel label) { return Info(label).name; }
std::string_view Name(FloorPattern pattern) {
  for (const auto& [name, value] : kFloorPatterns) {
    if (value == pattern) return name;
  }
  std::abort();
}

std::optional<RoomCategory> ParseRoomCategory(std::string_view name) {
  return Lookup(kRoomCategories, name, &RoomCategoryInfo::category);
}
std::optional<FurnitureType> ParseFurnitureType(std::string_view name) {
  return Lookup(kFurnitureTypes, name, &FurnitureTypeInfo::type);
}
std::optional<ObjectLabel> ParseObjectLabel(std::string_view name) {
  return Lookup(kObjectLabels, name, &ObjectLabelInfo::label);
}

std::vector<std::pair<std::string_view, RoomCategory>> RoomCategoryChoices() {
  return Choices(kRoomCategories, &RoomCategoryInfo::category);
}
std::vector<std::pair<std::string_view, FurnitureType>> FurnitureTypeChoices() {
  return Choices(kFurnitureTypes, &FurnitureTypeInfo::type);
}
std::vector<std::pair<std::string_view, ObjectLabel>> ObjectLabelChoices() {
  return Choices(kObjectLabels, &ObjectLabelInfo::label);
}
std::vector<std::pair<std::string_view, FloorPattern>> FloorPatternChoices() {
  return {std::begin(kFloorPatterns), std::end(kFloorPatterns)};
}

}  // namespace avs::sim
