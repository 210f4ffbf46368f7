#include "onboard/drivers/canopen/pdo.h"

#include <array>

#include "absl/strings/str_cat.h"
#include "onboard/drivers/canopen/canopen_protocol.h"
#include "onboard/drivers/canopen/cia402.h"

namespace avs::onboard::drivers::canopen {
namespace {

constexpr std::array<PdoObjectInfo, kPdoObjectCount> kInfo = {{
    {kControlwordIndex, 0, 2, true, "controlword"},
    {kTargetVelocityIndex, 0, 4, true, "target_velocity"},
    {kStatuswordIndex, 0, 2, false, "statusword"},
    {kVelocityActualIndex, 0, 4, false, "velocity_actual"},
    {kPositionActualIndex, 0, 4, false, "position_actual"},
}};

bool Fits(const PdoMapping& mapping, const CanFrame& frame) {
  return frame.id == mapping.cob_id && !frame.extended() && !frame.rtr() && !frame.error() &&
         frame.dlc >= PdoLength(mapping);
}

// Offsets are validated by CheckPdoMapping(); the guards keep an unvalidated
// mapping from touching memory outside the frame.
bool InFrame(const PdoEntry& e) { return e.offset_bytes + GetPdoObjectInfo(e.object).size_bytes <= hal::kCanMaxDlc; }

void PutObject(CanFrame* f, const PdoEntry& e, uint32_t value) {
  if (!InFrame(e)) return;
  if (GetPdoObjectInfo(e.object).size_bytes == 2) {
    PutLe16(&f->data[e.offset_bytes], static_cast<uint16_t>(value));
  } else {
    PutLe32(&f->data[e.offset_bytes], value);
  }
}

uint32_t GetObject(const CanFrame& f, const PdoEntry& e) {
  if (!InFrame(e)) return 0;
  return GetPdoObjectInfo(e.object).size_bytes == 2 ? GetLe16(&f.data[e.offset_bytes])
                                                    : GetLe32(&f.data[e.offset_bytes]);
}

}  // namespace

const PdoObjectInfo& GetPdoObjectInfo(PdoObject object) noexcept { return kInfo[static_cast<size_t>(object)]; }

PdoLayout DefaultPdoLayout(uint32_t node_id) {
  PdoLayout layout;
  layout.rpdos.push_back({RpdoCobId(1, node_id), {{PdoObject::kControlword, 0}, {PdoObject::kTargetVelocity, 2}}});
  layout.tpdos.push_back({TpdoCobId(1, node_id), {{PdoObject::kStatusword, 0}, {PdoObject::kVelocityActual, 2}}});
  layout.tpdos.push_back({TpdoCobId(2, node_id), {{PdoObject::kPositionActual, 0}}});
  return layout;
}

uint8_t PdoLength(const PdoMapping& mapping) noexcept {
  unsigned end = 0;
  for (const PdoEntry& e : mapping.entries) {
    const unsigned entry_end = e.offset_bytes + GetPdoObjectInfo(e.object).size_bytes;
    if (entry_end > end) end = entry_end;
  }
  return static_cast<uint8_t>(end > hal::kCanMaxDlc ? hal::kCanMaxDlc : end);
}

bool PdoContains(const PdoMapping& mapping, PdoObject object) noexcept {
  for (const PdoEntry& e : mapping.entries) {
    if (e.object == object) return true;
  }
  return false;
}

std::string CheckPdoMapping(const PdoMapping& mapping, bool master_to_drive) {
  if (!IsPdoCobId(mapping.cob_id)) {
    return absl::StrCat("COB-id 0x", absl::Hex(mapping.cob_id), " is outside the PDO range 0x181..0x57F");
  }
  if (mapping.entries.empty()) return "a PDO must map at least one object";
  uint8_t used = 0;  // byte occupancy
  for (const PdoEntry& e : mapping.entries) {
    const PdoObjectInfo& info = GetPdoObjectInfo(e.object);
    if (info.master_to_drive != master_to_drive) {
      return absl::StrCat(std::string(info.name), " cannot be mapped into a ", master_to_drive ? "RPDO" : "TPDO");
    }
    if (e.offset_bytes + info.size_bytes > hal::kCanMaxDlc) {
      return absl::StrCat(std::string(info.name), " at offset ", e.offset_bytes, " does not fit in 8 bytes");
    }
    const uint8_t bits = static_cast<uint8_t>(((1U << info.size_bytes) - 1) << e.offset_bytes);
    if ((used & bits) != 0) return absl::StrCat(std::string(info.name), " overlaps another object");
    used |= bits;
  }
  return {};
}

std::string CheckPdoLayout(const PdoLayout& layout) {
  for (const bool rx : {true, false}) {
    const auto& pdos = rx ? layout.rpdos : layout.tpdos;
    if (pdos.size() > 4) return absl::StrCat("at most 4 ", rx ? "RPDOs" : "TPDOs", " per axis");
    std::array<int, kPdoObjectCount> count{};
    for (const PdoMapping& m : pdos) {
      if (std::string err = CheckPdoMapping(m, rx); !err.empty()) return err;
      for (const PdoEntry& e : m.entries) ++count[static_cast<size_t>(e.object)];
    }
    for (size_t i = 0; i < kPdoObjectCount; ++i) {
      if (kInfo[i].master_to_drive != rx) continue;
      if (count[i] != 1) {
        return absl::StrCat(std::string(kInfo[i].name), " (0x", absl::Hex(kInfo[i].index),
                            ") must be mapped exactly once, found ", count[i]);
      }
    }
  }
  return {};
}

CanFrame PackRpdo(const PdoMapping& mapping, const RxPdoValues& values) noexcept {
  CanFrame f;
  f.id = mapping.cob_id;
  f.dlc = PdoLength(mapping);
  for (const PdoEntry& e : mapping.entries) {
    switch (e.object) {
      case PdoObject::kControlword: PutObject(&f, e, values.controlword); break;
      case PdoObject::kTargetVelocity: PutObject(&f, e, static_cast<uint32_t>(values.target_velocity)); break;
      default: break;
    }
  }
  return f;
}

CanFrame PackTpdo(const PdoMapping& mapping, const TxPdoValues& values) noexcept {
  CanFrame f;
  f.id = mapping.cob_id;
  f.dlc = PdoLength(mapping);
  for (const PdoEntry& e : mapping.entries) {
    switch (e.object) {
      case PdoObject::kStatusword: PutObject(&f, e, values.statusword); break;
      case PdoObject::kVelocityActual: PutObject(&f, e, static_cast<uint32_t>(values.velocity_actual)); break;
      case PdoObject::kPositionActual: PutObject(&f, e, static_cast<uint32_t>(values.position_actual)); break;
      default: break;
    }
  }
  return f;
}

bool UnpackRpdo(const PdoMapping& mapping, const CanFrame& frame, RxPdoValues* values, uint8_t* present) noexcept {
  if (!Fits(mapping, frame)) return false;
  for (const PdoEntry& e : mapping.entries) {
    const uint32_t v = GetObject(frame, e);
    switch (e.object) {
      case PdoObject::kControlword: values->controlword = static_cast<uint16_t>(v); break;
      case PdoObject::kTargetVelocity: values->target_velocity = static_cast<int32_t>(v); break;
      default: continue;
    }
    *present |= PdoBit(e.object);
  }
  return true;
}

bool UnpackTpdo(const PdoMapping& mapping, const CanFrame& frame, TxPdoValues* values, uint8_t* present) noexcept {
  if (!Fits(mapping, frame)) return false;
  for (const PdoEntry& e : mapping.entries) {
    const uint32_t v = GetObject(frame, e);
    switch (e.object) {
      case PdoObject::kStatusword: values->statusword = static_cast<uint16_t>(v); break;
      case PdoObject::kVelocityActual: values->velocity_actual = static_cast<int32_t>(v); break;
      case PdoObject::kPositionActual: values->position_actual = static_cast<int32_t>(v); break;
      default: continue;
    }
    *present |= PdoBit(e.object);
  }
  return true;
}

}  // namespace avs::onboard::drivers::canopen
