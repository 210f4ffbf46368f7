#!/usr/bin/env node
// Checks MCAP files with an independent reader (@mcap/core, Foxglove's TypeScript
// implementation) and decodes every message with the protobuf schema embedded in
// the file, using nothing but that schema.
//
//   node onboard/recorder/mcap/mcap_verify.mjs FILE...
//
// For each file: opens it with McapIndexedReader (footer, summary and its CRC),
// checks the summary (Statistics present and consistent with the schemas,
// channels and chunk indexes; every Summary Offset group spans records of its
// opcode; every Chunk Index points at a Chunk whose Message Index records follow
// it), checks the data section CRC, reads the whole file once more with
// McapStreamReader (which validates every chunk CRC), iterates every message
// through the index in log-time order, and decodes each with its schema's
// FileDescriptorSet: every byte must be consumed, every field must be declared,
// every wire type must match the declared type.
//
// Prints one line per message on stdout, tab-separated:
//   topic, log_time, publish_time, sequence, schema name, message as proto3 JSON
// (original field names, 64-bit integers as strings, Timestamp as RFC 3339, float
// specials as "Infinity"/"-Infinity"/"NaN", negative zero as "-0") so that a caller can compare what was
// decoded with what it wrote. A summary per file goes to stderr. Exit code 0 when
// every file passed, 1 on the first problem (named on stderr), 2 for bad usage.
//
// @mcap/core is loaded from tools/node_modules (run `npm ci` in tools/), or from
// the node_modules folder named by AVS_NODE_MODULES.

import { readFileSync } from "node:fs";
import { createRequire } from "node:module";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const modules = process.env.AVS_NODE_MODULES ?? path.resolve(here, "../../../tools/node_modules");
const require = createRequire(path.join(modules, "noop.js"));
let McapIndexedReader, McapStreamReader, crc32;
try {
  ({ McapIndexedReader, McapStreamReader } = require("@mcap/core"));
  ({ crc32 } = require("@foxglove/crc"));
} catch (e) {
  console.error(`mcap_verify: cannot load @mcap/core from ${modules} (run 'npm ci' in tools/): ${e.message}`);
  process.exit(1);
}

class VerifyError extends Error {}
function fail(message) {
  throw new VerifyError(message);
}

// ---- Minimal protobuf wire-format reader ----

class Wire {
  constructor(bytes, what) {
    this.bytes = bytes;
    this.pos = 0;
    this.what = what;
  }
  done() {
    return this.pos >= this.bytes.length;
  }
  varint() {
    let result = 0n;
    for (let shift = 0n; shift < 70n; shift += 7n) {
      if (this.pos >= this.bytes.length) fail(`${this.what}: truncated varint at byte ${this.pos}`);
      const b = this.bytes[this.pos++];
      result |= BigInt(b & 0x7f) << shift;
      if ((b & 0x80) === 0) return BigInt.asUintN(64, result);
    }
    fail(`${this.what}: varint longer than 10 bytes at byte ${this.pos}`);
  }
  take(n) {
    if (n > this.bytes.length - this.pos) {
      fail(`${this.what}: ${n} bytes needed at byte ${this.pos}, ${this.bytes.length - this.pos} left`);
    }
    const out = this.bytes.subarray(this.pos, this.pos + n);
    this.pos += n;
    return out;
  }
  // Next field: { number, wireType, value } where value is a BigInt (varint) or bytes.
  field() {
    const key = this.varint();
    const number = Number(key >> 3n);
    const wireType = Number(key & 7n);
    if (number === 0) fail(`${this.what}: field number 0 at byte ${this.pos}`);
    switch (wireType) {
      case 0:
        return { number, wireType, value: this.varint() };
      case 1:
        return { number, wireType, value: this.take(8) };
      case 2: {
        const n = this.varint();
        if (n > BigInt(this.bytes.length)) fail(`${this.what}: length ${n} past the end`);
        return { number, wireType, value: this.take(Number(n)) };
      }
      case 5:
        return { number, wireType, value: this.take(4) };
      default:
        fail(`${this.what}: unsupported wire type ${wireType} (field ${number}) at byte ${this.pos}`);
    }
  }
}

const utf8 = new TextDecoder("utf-8", { fatal: true });
function str(bytes, what) {
  try {
    return utf8.decode(bytes);
  } catch {
    fail(`${what}: invalid UTF-8`);
  }
}

// ---- google.protobuf.FileDescriptorSet, the parts needed to decode messages ----

function parseFields(bytes, what, handlers) {
  const w = new Wire(bytes, what);
  while (!w.done()) {
    const f = w.field();
    const h = handlers[f.number];
    if (h) h(f);
  }
}

function parseEnum(bytes, scope, types) {
  const e = { kind: "enum", name: "", values: new Map() };
  parseFields(bytes, "EnumDescriptorProto", {
    1: (f) => (e.name = str(f.value, "enum name")),
    2: (f) => {
      const v = { name: "", number: 0 };
      parseFields(f.value, "EnumValueDescriptorProto", {
        1: (g) => (v.name = str(g.value, "enum value name")),
        2: (g) => (v.number = Number(BigInt.asIntN(32, g.value))),
      });
      e.values.set(v.number, v.name);
    },
  });
  types.set(`${scope}.${e.name}`, e);
}

function parseMessageType(bytes, scope, types) {
  const m = { kind: "message", name: "", fields: new Map(), mapEntry: false };
  const nested = [];
  const enums = [];
  parseFields(bytes, "DescriptorProto", {
    1: (f) => (m.name = str(f.value, "message name")),
    2: (f) => {
      const field = { name: "", number: 0, label: 1, type: 0, typeName: "", packed: undefined };
      parseFields(f.value, "FieldDescriptorProto", {
        1: (g) => (field.name = str(g.value, "field name")),
        3: (g) => (field.number = Number(g.value)),
        4: (g) => (field.label = Number(g.value)),
        5: (g) => (field.type = Number(g.value)),
        6: (g) => (field.typeName = str(g.value, "type name")),
        8: (g) =>
          parseFields(g.value, "FieldOptions", { 2: (h) => (field.packed = h.value !== 0n) }),
      });
      m.fields.set(field.number, field);
    },
    3: (f) => nested.push(f.value),
    4: (f) => enums.push(f.value),
    7: (f) => parseFields(f.value, "MessageOptions", { 7: (g) => (m.mapEntry = g.value !== 0n) }),
  });
  const full = `${scope}.${m.name}`;
  types.set(full, m);
  for (const n of nested) parseMessageType(n, full, types);
  for (const e of enums) parseEnum(e, full, types);
}

// Returns Map(full name with leading dot -> message or enum type).
function parseFileDescriptorSet(bytes, schemaName) {
  const types = new Map();
  const files = new Set();
  const imports = [];
  parseFields(bytes, `schema ${schemaName}: FileDescriptorSet`, {
    1: (f) => {
      let pkg = "";
      let name = "";
      const messages = [];
      const enums = [];
      parseFields(f.value, "FileDescriptorProto", {
        1: (g) => (name = str(g.value, "file name")),
        2: (g) => (pkg = str(g.value, "package")),
        3: (g) => imports.push(str(g.value, "dependency")),
        4: (g) => messages.push(g.value),
        5: (g) => enums.push(g.value),
      });
      files.add(name);
      const scope = pkg ? `.${pkg}` : "";
      for (const m of messages) parseMessageType(m, scope, types);
      for (const e of enums) parseEnum(e, scope, types);
    },
  });
  for (const dep of imports) {
    if (!files.has(dep)) fail(`schema ${schemaName}: imports ${dep}, which the FileDescriptorSet does not hold`);
  }
  for (const [typeName, t] of types) {
    if (t.kind !== "message") continue;
    for (const field of t.fields.values()) {
      if ((field.type === 11 || field.type === 14) && !types.has(field.typeName)) {
        fail(`schema ${schemaName}: ${typeName}.${field.name} refers to undefined type ${field.typeName}`);
      }
    }
  }
  if (!types.has(`.${schemaName}`)) fail(`schema ${schemaName}: the FileDescriptorSet does not define it`);
  return types;
}

// ---- Decoding a message into proto3 JSON (original field names) ----

const VARINT_TYPES = new Set([3, 4, 5, 8, 13, 14, 17, 18]);
const FIXED64_TYPES = new Set([1, 6, 16]);
const FIXED32_TYPES = new Set([2, 7, 15]);

function jsonNumber(x) {
  if (Number.isNaN(x)) return "NaN";
  if (x === Infinity) return "Infinity";
  if (x === -Infinity) return "-Infinity";
  if (Object.is(x, -0)) return "-0";  // JSON.stringify would write 0 and lose the sign
  return x;
}

function scalar(type, wireType, value, what) {
  const expected = VARINT_TYPES.has(type) ? 0 : FIXED64_TYPES.has(type) ? 1 : FIXED32_TYPES.has(type) ? 5 : 2;
  if (wireType !== expected) fail(`${what}: wire type ${wireType}, the schema says type ${type}`);
  const view = wireType === 1 || wireType === 5 ? new DataView(value.buffer, value.byteOffset, value.byteLength) : null;
  switch (type) {
    case 1: return jsonNumber(view.getFloat64(0, true));
    case 2: return jsonNumber(view.getFloat32(0, true));
    case 3: return BigInt.asIntN(64, value).toString();
    case 4: return value.toString();
    case 5: return Number(BigInt.asIntN(32, value));
    case 6: return view.getBigUint64(0, true).toString();
    case 7: return view.getUint32(0, true);
    case 8: return value !== 0n;
    case 9: return str(value, what);
    case 12: return Buffer.from(value).toString("base64");
    case 13: return Number(BigInt.asUintN(32, value));
    case 14: return Number(BigInt.asIntN(32, value));
    case 15: return view.getInt32(0, true);
    case 16: return view.getBigInt64(0, true).toString();
    case 17: { const u = BigInt.asUintN(32, value); return Number(BigInt.asIntN(32, (u >> 1n) ^ -(u & 1n))); }
    case 18: return BigInt.asIntN(64, (value >> 1n) ^ -(value & 1n)).toString();
    default: fail(`${what}: unsupported field type ${type}`);
  }
}

// Elements of a packed repeated scalar field.
function unpack(type, bytes, what) {
  const w = new Wire(bytes, what);
  const out = [];
  while (!w.done()) {
    if (VARINT_TYPES.has(type)) out.push(scalar(type, 0, w.varint(), what));
    else if (FIXED64_TYPES.has(type)) out.push(scalar(type, 1, w.take(8), what));
    else if (FIXED32_TYPES.has(type)) out.push(scalar(type, 5, w.take(4), what));
    else fail(`${what}: type ${type} cannot be packed`);
  }
  return out;
}

function timestampJson(msg, what) {
  const seconds = BigInt(msg.seconds ?? "0");
  const nanos = msg.nanos ?? 0;
  const date = new Date(Number(seconds) * 1000);
  if (Number.isNaN(date.getTime()) || nanos < 0 || nanos > 999999999) fail(`${what}: Timestamp out of range`);
  const base = date.toISOString().slice(0, 19);
  return nanos === 0 ? `${base}Z` : `${base}.${String(nanos).padStart(9, "0")}Z`;
}

const UNSUPPORTED_WKT = /^\.google\.protobuf\.(Any|Duration|Struct|Value|ListValue|FieldMask|.*Value)$/;

function decode(types, typeName, bytes, what) {
  const t = types.get(typeName);
  const out = {};
  const w = new Wire(bytes, what);
  while (!w.done()) {
    const f = w.field();
    const field = t.fields.get(f.number);
    if (!field) fail(`${what}: field ${f.number} is not declared in ${typeName}`);
    const fwhat = `${what}.${field.name}`;
    let values;
    if (field.type === 11) {
      if (f.wireType !== 2) fail(`${fwhat}: wire type ${f.wireType} for a message field`);
      values = [decodeValue(types, field.typeName, f.value, fwhat)];
    } else if (field.type === 10) {
      fail(`${fwhat}: groups are not supported`);
    } else if (field.label === 3 && f.wireType === 2 && field.type !== 9 && field.type !== 12) {
      values = unpack(field.type, f.value, fwhat);
    } else {
      values = [scalar(field.type, f.wireType, f.value, fwhat)];
    }
    if (field.label === 3) {
      (out[field.name] ??= []).push(...values);
    } else {
      out[field.name] = values[0];
    }
  }
  if (t.mapEntry) return out;
  // Map fields: repeated entry messages become objects.
  for (const field of t.fields.values()) {
    const entryType = field.type === 11 ? types.get(field.typeName) : null;
    if (entryType?.mapEntry && out[field.name]) {
      out[field.name] = Object.fromEntries(out[field.name].map((e) => [String(e.key ?? ""), e.value]));
    }
  }
  return out;
}

function decodeValue(types, typeName, bytes, what) {
  if (UNSUPPORTED_WKT.test(typeName)) fail(`${what}: well-known type ${typeName} has no JSON mapping here`);
  const msg = decode(types, typeName, bytes, what);
  if (typeName === ".google.protobuf.Timestamp") return timestampJson(msg, what);
  return msg;
}

// ---- MCAP checks ----

const OP = { Schema: 3, Channel: 4, Chunk: 6, MessageIndex: 7, ChunkIndex: 8, Statistics: 11, MetadataIndex: 13 };

// Opcodes of the records in [start, start + length) of the file, walking by record prefixes.
function recordOpcodes(buf, start, length, what) {
  const view = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
  const ops = [];
  let pos = Number(start);
  const end = pos + Number(length);
  if (end > buf.length) fail(`${what}: [${start}, +${length}) is past the end of the file`);
  while (pos < end) {
    if (end - pos < 9) fail(`${what}: partial record prefix at ${pos}`);
    const len = view.getBigUint64(pos + 1, true);
    if (len > BigInt(end - pos - 9)) fail(`${what}: record at ${pos} runs past the group end`);
    ops.push(view.getUint8(pos));
    pos += 9 + Number(len);
  }
  return ops;
}

async function verifyFile(file, out) {
  const buf = readFileSync(file);
  const readable = {
    size: async () => BigInt(buf.length),
    read: async (offset, length) => {
      if (offset + length > BigInt(buf.length)) fail(`read past the end: ${offset} + ${length}`);
      return buf.subarray(Number(offset), Number(offset + length));
    },
  };
  const reader = await McapIndexedReader.Initialize({ readable });

  // Summary.
  const stats = reader.statistics;
  if (!stats) fail("no Statistics record in the summary");
  if (stats.schemaCount !== reader.schemasById.size) fail(`Statistics.schema_count ${stats.schemaCount} != ${reader.schemasById.size} schemas`);
  if (stats.channelCount !== reader.channelsById.size) fail(`Statistics.channel_count ${stats.channelCount} != ${reader.channelsById.size} channels`);
  if (stats.chunkCount !== reader.chunkIndexes.length) fail(`Statistics.chunk_count ${stats.chunkCount} != ${reader.chunkIndexes.length} chunk indexes`);
  if (stats.messageCount > 0n && reader.chunkIndexes.length === 0) fail("messages but no chunk indexes");
  const present = {
    [OP.Schema]: reader.schemasById.size > 0,
    [OP.Channel]: reader.channelsById.size > 0,
    [OP.ChunkIndex]: reader.chunkIndexes.length > 0,
    [OP.Statistics]: true,
  };
  for (const [op, needed] of Object.entries(present)) {
    if (needed && !reader.summaryOffsetsByOpcode.has(Number(op))) fail(`no Summary Offset for opcode ${op}`);
  }
  for (const [op, group] of reader.summaryOffsetsByOpcode) {
    const ops = recordOpcodes(buf, group.groupStart, group.groupLength, `Summary Offset group ${op}`);
    if (ops.length === 0 || ops.some((o) => o !== op)) fail(`Summary Offset group ${op} holds records ${ops}`);
  }
  const expectedGroupSizes = { [OP.Schema]: reader.schemasById.size, [OP.Channel]: reader.channelsById.size, [OP.ChunkIndex]: reader.chunkIndexes.length };
  for (const [op, n] of Object.entries(expectedGroupSizes)) {
    const group = reader.summaryOffsetsByOpcode.get(Number(op));
    if (group && recordOpcodes(buf, group.groupStart, group.groupLength, "group").length !== n) {
      fail(`Summary Offset group ${op} does not hold all ${n} records`);
    }
  }
  for (const channel of reader.channelsById.values()) {
    if (channel.messageEncoding !== "protobuf") fail(`channel ${channel.topic}: encoding ${channel.messageEncoding}`);
    const schema = reader.schemasById.get(channel.schemaId);
    if (!schema || schema.encoding !== "protobuf") fail(`channel ${channel.topic}: no protobuf schema`);
  }
  for (const ci of reader.chunkIndexes) {
    const ops = recordOpcodes(buf, ci.chunkStartOffset, ci.chunkLength, "chunk");
    if (ops.length !== 1 || ops[0] !== OP.Chunk) fail(`Chunk Index points at ${ops} at ${ci.chunkStartOffset}`);
    const mi = recordOpcodes(buf, ci.chunkStartOffset + ci.chunkLength, ci.messageIndexLength, "message indexes");
    if (mi.some((o) => o !== OP.MessageIndex) || mi.length !== ci.messageIndexOffsets.size) {
      fail(`chunk at ${ci.chunkStartOffset}: ${mi.length} records after it, ${ci.messageIndexOffsets.size} message indexes indexed`);
    }
  }

  // Data section CRC (McapIndexedReader reads it but does not check it).
  if (reader.dataSectionCrc !== undefined) {
    const crc = crc32(buf.subarray(0, Number(reader.dataEndOffset)));
    if (crc !== reader.dataSectionCrc) fail(`data section CRC ${crc} != DataEnd's ${reader.dataSectionCrc}`);
  }

  // Linear pass with the stream reader (validates chunk CRCs; must reach the end).
  const stream = new McapStreamReader({ validateCrcs: true });
  stream.append(buf);
  let streamed = 0n;
  let record;
  while ((record = stream.nextRecord())) {
    if (record.type === "Message") streamed++;
  }
  if (!stream.done()) fail(`stream reader stopped with ${stream.bytesRemaining()} bytes unread`);
  if (streamed !== stats.messageCount) fail(`stream reader saw ${streamed} messages, Statistics says ${stats.messageCount}`);

  // Indexed pass in log-time order, decoding each message with its schema.
  const typesBySchema = new Map();
  const perChannel = new Map();
  let last = -1n;
  let count = 0n;
  for await (const m of reader.readMessages()) {
    const channel = reader.channelsById.get(m.channelId);
    const schema = reader.schemasById.get(channel.schemaId);
    if (!typesBySchema.has(schema.id)) typesBySchema.set(schema.id, parseFileDescriptorSet(schema.data, schema.name));
    if (m.logTime < last) fail(`messages out of log-time order at ${m.logTime}`);
    last = m.logTime;
    const decoded = decodeValue(typesBySchema.get(schema.id), `.${schema.name}`, m.data, `${channel.topic}@${m.logTime}`);
    out.push([channel.topic, m.logTime, m.publishTime, m.sequence, schema.name, JSON.stringify(decoded)].join("\t"));
    perChannel.set(m.channelId, (perChannel.get(m.channelId) ?? 0n) + 1n);
    count++;
  }
  if (count !== stats.messageCount) fail(`index yields ${count} messages, Statistics says ${stats.messageCount}`);
  for (const [id, n] of stats.channelMessageCounts) {
    if ((perChannel.get(id) ?? 0n) !== n) fail(`channel ${id}: ${perChannel.get(id) ?? 0n} messages, Statistics says ${n}`);
  }
  return { messages: count, chunks: reader.chunkIndexes.length, channels: reader.channelsById.size };
}

async function main() {
  const files = process.argv.slice(2);
  if (files.length === 0 || files.includes("--help")) {
    console.error("usage: node mcap_verify.mjs FILE...");
    process.exit(files.length === 0 ? 2 : 0);
  }
  for (const file of files) {
    const lines = [];
    try {
      const r = await verifyFile(file, lines);
      process.stdout.write(lines.map((l) => l + "\n").join(""));
      console.error(`mcap_verify: ${file}: ok: ${r.messages} messages in ${r.chunks} chunks on ${r.channels} channels, all decoded`);
    } catch (e) {
      console.error(`mcap_verify: ${file}: ${e instanceof VerifyError ? "" : "@mcap/core: "}${e.message}`);
      process.exit(1);
    }
  }
}

await main();
