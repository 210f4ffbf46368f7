// Process data objects of the CiA 402 velocity-mode subset (DESIGN.md §5):
// which object sits at which byte offset of which PDO, and packing/unpacking
// of PDO frames. The mapping comes from firmware_config (drives_config.h) and
// must match the mapping configured in the drive (objects 0x1600.. for RPDOs,
// 0x1A00.. for TPDOs, CiA 301 §7.5.2.36).
//
// Objects (CiA 402-2): controlword 0x6040 u16 and target velocity 0x60FF i32
// (master -> drive, RPDO); statusword 0x6041 u16, velocity actual value 0x606C
// i32, position actual value 0x6064 i32 (drive -> master, TPDO). All little
// endian. Velocities are in counts per second and positions in counts (the
// drive's default factor group).
//
// Invariants of a valid layout (CheckPdoLayout): every entry fits inside 8
// bytes, entries of one PDO do not overlap, every object of a direction is
// mapped exactly once, objects sit in PDOs of their direction. Pack/Unpack are
// noexcept, allocation-free and RT-safe; a frame shorter than its mapping is
// not processed (CiA 301 §7.2.2.4.2).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "onboard/hal/can/can_frame.h"

namespace avs::onboard::drivers::canopen {

using hal::CanFrame;

enum class PdoObject : uint8_t { kControlword, kTargetVelocity, kStatusword, kVelocityActual, kPositionActual };
inline constexpr size_t kPdoObjectCount = 5;

struct PdoObjectInfo {
  uint16_t index;
  uint8_t subindex;
  uint8_t size_bytes;
  bool master_to_drive;   // true: RPDO object
  std::string_view name;  // config spelling
};
const PdoObjectInfo& GetPdoObjectInfo(PdoObject object) noexcept;
constexpr uint8_t PdoBit(PdoObject object) { return static_cast<uint8_t>(1U << static_cast<unsigned>(object)); }

struct PdoEntry {
  PdoObject object = PdoObject::kControlword;
  uint8_t offset_bytes = 0;
  friend bool operator==(const PdoEntry&, const PdoEntry&) = default;
};

struct PdoMapping {
  uint32_t cob_id = 0;
  std::vector<PdoEntry> entries;
  friend bool operator==(const PdoMapping&, const PdoMapping&) = default;
};

struct PdoLayout {
  std::vector<PdoMapping> rpdos;  // master -> drive
  std::vector<PdoMapping> tpdos;  // drive -> master
  friend bool operator==(const PdoLayout&, const PdoLayout&) = default;
};

// RPDO1 0x200+n: controlword @0, target velocity @2; TPDO1 0x180+n: statusword
// @0, velocity actual @2; TPDO2 0x280+n: position actual @0.
PdoLayout DefaultPdoLayout(uint32_t node_id);

// Length in bytes (the dlc the PDO is sent with).
uint8_t PdoLength(const PdoMapping& mapping) noexcept;
bool PdoContains(const PdoMapping& mapping, PdoObject object) noexcept;

// Problems with one mapping / a whole layout, or "" when valid.
std::string CheckPdoMapping(const PdoMapping& mapping, bool master_to_drive);
std::string CheckPdoLayout(const PdoLayout& layout);

struct RxPdoValues {  // RPDO content
  uint16_t controlword = 0;
  int32_t target_velocity = 0;  // counts/s
};
struct TxPdoValues {  // TPDO content
  uint16_t statusword = 0;
  int32_t velocity_actual = 0;  // counts/s
  int32_t position_actual = 0;  // counts
};

CanFrame PackRpdo(const PdoMapping& mapping, const RxPdoValues& values) noexcept;
CanFrame PackTpdo(const PdoMapping& mapping, const TxPdoValues& values) noexcept;
// Reads the objects of `mapping` from `frame` into *values and sets their
// PdoBit in *present. False (nothing read) if the id differs or the frame is
// shorter than the mapping.
bool UnpackRpdo(const PdoMapping& mapping, const CanFrame& frame, RxPdoValues* values, uint8_t* present) noexcept;
bool UnpackTpdo(const PdoMapping& mapping, const CanFrame& frame, TxPdoValues* values, uint8_t* present) noexcept;

}  // namespace avs::onboard::drivers::canopen
