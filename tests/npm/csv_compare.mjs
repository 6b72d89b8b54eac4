// csv_compare: what tests/npm/mcap_check.mjs and tests/npm/rosbag2_check.mjs share: the ros2idl
// decoder of a message type (@foxglove/ros2idl-parser, @foxglove/rosmsg2-serialization), the
// flattening of a decoded message into the columns `corvus bag export` writes, and the comparison
// of a topic's decoded messages with the CSV that `corvus bag export --csv TOPIC CSVFILE` wrote.
import { readFile } from "node:fs/promises";

import { parseRos2idl } from "@foxglove/ros2idl-parser";
import { MessageReader } from "@foxglove/rosmsg2-serialization";

export class CheckError extends Error {}

export function fail(message) {
  throw new CheckError(message);
}

export function oneLine(e) {
  return String(e instanceof Error ? e.message : e).replace(/\s*\n\s*/g, " ");
}

export function jsonReplacer(_key, value) {
  if (typeof value === "bigint") return value.toString();
  if (value instanceof Map) return Object.fromEntries(value);
  return value;
}

// ---- arguments ----------------------------------------------------------------------------------

// FILE [--csv TOPIC CSVFILE]... -> { file, csvs: [{ topic, path }] }; undefined for a bad command line.
export function parseArgs(argv) {
  if (argv.length === 0 || argv[0] === "--help" || argv[0] === "-h") {
    return undefined;
  }
  const file = argv[0];
  const csvs = [];
  for (let i = 1; i < argv.length; ) {
    if (argv[i] === "--csv" && i + 2 < argv.length) {
      csvs.push({ topic: argv[i + 1], path: argv[i + 2] });
      i += 3;
    } else {
      return undefined;
    }
  }
  return { file, csvs };
}

// ---- decoding -----------------------------------------------------------------------------------

// The decoder of a message type from its ros2idl text (per IDL a line of 80 '=', a line
// "IDL: pkg/msg/Type" and that IDL; in an MCAP schema the main IDL comes first without them),
// parsed as one IDL. Its root is the struct named as the type ("corvus/msg/Schedule"):
// MessageReader takes the first non-constant definition as the root, which is not the message
// type when the IDL defines helper structs before it. `what` names the definition in errors.
export function ros2idlDecoder(text, rootName, what) {
  let definitions;
  try {
    definitions = parseRos2idl(text);
  } catch (e) {
    fail(`${what}: ros2idl does not parse: ${oneLine(e)}`);
  }
  const root = definitions.find((d) => d.name === rootName);
  if (root === undefined) {
    fail(
      `${what}: its IDL defines no struct of that name (it defines: ` +
        `${definitions.map((d) => d.name || "''").join(", ")})`,
    );
  }
  const ordered = [root, ...definitions.filter((d) => d !== root)];
  const byName = new Map(definitions.map((d) => [d.name ?? "", d.definitions]));
  return { reader: new MessageReader(ordered), root, byName };
}

// ---- flattening, as `corvus bag export` does ---------------------------------------------------

function childPath(prefix, name) {
  return prefix === "" ? String(name) : `${prefix}.${name}`;
}

// A default message of a type as a tree: fixed arrays at their length, sequences empty (the
// C++ schema Value that an export's shape starts from).
function schemaShape(fields, byName) {
  const out = {};
  for (const f of fields) {
    if (f.isConstant === true) continue;
    const element = () => {
      if (f.isComplex === true) {
        const nested = byName.get(f.type);
        if (nested === undefined) fail(`unknown type ${f.type}`);
        return schemaShape(nested, byName);
      }
      return null; // a leaf
    };
    if (f.isArray === true) {
      out[f.name] = f.arrayLength !== undefined ? Array.from({ length: f.arrayLength }, element) : [];
    } else {
      out[f.name] = element();
    }
  }
  return out;
}

// Merges a decoded message into a shape: a sequence's shape holds as many elements as its longest
// instance, each element merged from every message that has one there (bag_export.cpp merge_shape).
function mergeShape(shape, v) {
  if (Array.isArray(shape)) {
    for (let i = 0; i < v.length; ++i) {
      shape[i] = i < shape.length ? mergeShape(shape[i], v[i]) : shapeOf(v[i]);
    }
  } else if (shape !== null) {
    for (const key of Object.keys(shape)) shape[key] = mergeShape(shape[key], v[key]);
  }
  return shape;
}

// The shape of one decoded value: arrays (typed arrays too) of shapes, structs of shapes, null leaves.
function shapeOf(v) {
  if (Array.isArray(v) || ArrayBuffer.isView(v)) return Array.from(v, shapeOf);
  if (v !== null && typeof v === "object") {
    return Object.fromEntries(Object.entries(v).map(([key, x]) => [key, shapeOf(x)]));
  }
  return null;
}

function shapeColumns(shape, prefix, out) {
  if (Array.isArray(shape)) {
    shape.forEach((item, i) => shapeColumns(item, childPath(prefix, i), out));
  } else if (shape !== null && typeof shape === "object") {
    for (const key of Object.keys(shape)) shapeColumns(shape[key], childPath(prefix, key), out);
  } else {
    out.push(prefix === "" ? "value" : prefix);
  }
  return out;
}

// path -> leaf value of one decoded message (paths beyond its sequences are absent).
function flatten(v, prefix, out) {
  if (Array.isArray(v) || ArrayBuffer.isView(v)) {
    for (let i = 0; i < v.length; ++i) flatten(v[i], childPath(prefix, i), out);
  } else if (v !== null && typeof v === "object") {
    for (const key of Object.keys(v)) flatten(v[key], childPath(prefix, key), out);
  } else {
    out.set(prefix === "" ? "value" : prefix, v);
  }
  return out;
}

// ---- CSV ----------------------------------------------------------------------------------------

// RFC 4180: fields separated by ',', records by '\n' (or "\r\n"); a quoted field may hold ',',
// '"' (doubled) and line breaks.
function parseCsv(text, where) {
  const rows = [];
  let row = [];
  let cell = "";
  let i = 0;
  let quoted = false;
  let atCellStart = true;
  while (i < text.length) {
    const c = text[i];
    if (quoted) {
      if (c === '"') {
        if (text[i + 1] === '"') {
          cell += '"';
          i += 2;
          continue;
        }
        quoted = false;
        ++i;
        if (i < text.length && text[i] !== "," && text[i] !== "\n" && text[i] !== "\r") {
          fail(`${where}: line ${rows.length + 1}: text after a closing quote`);
        }
        continue;
      }
      cell += c;
      ++i;
      continue;
    }
    if (c === '"' && atCellStart) {
      quoted = true;
      atCellStart = false;
      ++i;
    } else if (c === ",") {
      row.push(cell);
      cell = "";
      atCellStart = true;
      ++i;
    } else if (c === "\n" || (c === "\r" && text[i + 1] === "\n")) {
      row.push(cell);
      rows.push(row);
      row = [];
      cell = "";
      atCellStart = true;
      i += c === "\r" ? 2 : 1;
    } else {
      cell += c;
      atCellStart = false;
      ++i;
    }
  }
  if (quoted) fail(`${where}: unterminated quoted field`);
  if (!atCellStart || cell !== "" || row.length > 0) {
    row.push(cell);
    rows.push(row);
  }
  return rows;
}

function show(v) {
  if (v === undefined) return "(absent)";
  if (typeof v === "string") return JSON.stringify(v);
  return String(v);
}

function showCell(s) {
  return s === "" ? "(empty)" : JSON.stringify(s);
}

// Does the CSV cell say what the decoded value is? What `corvus bag export` prints
// (nodes/tools/message_value.hpp to_value, message_value.cpp format_double, bag_export.cpp):
//   - booleans: "true" / "false" (we also accept "1" / "0");
//   - integers of every width, uint8 and octet included (enumerations, flags, uint8 sequences:
//     one column per element, no byte strings): decimal, e.g. 12, -1, 3600000000000;
//   - float32 / float64: shortest round trip of the double, Python-repr style ("12.0", "0.1",
//     "1e+16", "1.5e-05"), "nan", "inf", "-inf"; compared as numbers;
//   - strings: the raw characters, RFC 4180-quoted only when they hold ',', '"', CR or LF;
//   - an element beyond a message's sequence: an empty cell.
function cellMatches(v, cell) {
  if (v === undefined) return cell === "";
  switch (typeof v) {
    case "bigint":
      return cell === v.toString();
    case "boolean":
      return v ? cell === "true" || cell === "1" : cell === "false" || cell === "0";
    case "string":
      return cell === v;
    case "number": {
      if (cell === "nan") return Number.isNaN(v);
      if (cell === "inf") return v === Infinity;
      if (cell === "-inf") return v === -Infinity;
      if (cell.trim() === "" || cell !== cell.trim()) return false;
      const x = Number(cell);
      return !Number.isNaN(x) && x === v;
    }
    default:
      return false;
  }
}

// ---- comparison with `corvus bag export` --------------------------------------------------------

// Reads what `corvus bag export --csv TOPIC CSVFILE` wrote: { path, header, data (rows), csvColumns }.
export async function readExportCsv(tool, topic, csvPath) {
  let text;
  try {
    text = await readFile(csvPath, "utf8");
  } catch (e) {
    fail(`${tool}: ${topic}: cannot read ${csvPath}: ${oneLine(e)}`);
  }
  const rows = parseCsv(text, csvPath);
  if (rows.length === 0) fail(`${tool}: ${topic}: ${csvPath} is empty (no header row)`);
  const [header, ...data] = rows;
  if (header[0] !== "recv_time_ns") {
    fail(`${tool}: ${topic}: ${csvPath}: first column is '${header[0]}', not 'recv_time_ns'`);
  }
  return { path: csvPath, header, data, csvColumns: header.slice(1) };
}

// Compares that CSV with the topic's decoded messages (`decoded`: { logTime: bigint, value }, in
// the order the export writes them) decoded with `decoder` (ros2idlDecoder): the columns, then
// row by row and cell by cell. `source` names the checked file in the messages ("mcap", "bag").
// Returns the line to print; throws a CheckError "TOOL: TOPIC ..." at the first difference.
export function compareRows(tool, source, topic, csv, decoder, decoded) {
  const { path: csvPath, header, data, csvColumns } = csv;
  // The expected columns: the type's, with every sequence as long as its longest instance.
  let shape = schemaShape(decoder.root.definitions, decoder.byName);
  for (const m of decoded) shape = mergeShape(shape, m.value);
  const fileColumns = shapeColumns(shape, "", []);

  const dup = csvColumns.filter((c, i) => csvColumns.indexOf(c) !== i);
  if (dup.length > 0) fail(`${tool}: ${topic}: ${csvPath}: repeated columns: ${[...new Set(dup)].join(", ")}`);
  const inCsv = new Set(csvColumns);
  const inFile = new Set(fileColumns);
  const missing = fileColumns.filter((c) => !inCsv.has(c));
  const extra = csvColumns.filter((c) => !inFile.has(c));
  if (missing.length > 0 || extra.length > 0) {
    fail(
      `${tool}: ${topic}: columns differ: missing from csv [${missing.join(", ")}], ` +
        `extra in csv [${extra.join(", ")}]`,
    );
  }
  const firstOutOfOrder = fileColumns.findIndex((c, i) => csvColumns[i] !== c);
  if (firstOutOfOrder !== -1) {
    fail(
      `${tool}: ${topic}: columns in another order: csv column ${firstOutOfOrder + 2} is ` +
        `${csvColumns[firstOutOfOrder]}, field order puts ${fileColumns[firstOutOfOrder]} there`,
    );
  }
  if (data.length !== decoded.length) {
    fail(`${tool}: ${topic}: ${source} has ${decoded.length} messages, csv has ${data.length} rows`);
  }
  data.forEach((row, r) => {
    const rowNumber = r + 1; // data rows from 1, the header not counted
    if (row.length !== header.length) {
      fail(`${tool}: ${topic} row ${rowNumber}: ${row.length} cells, the header has ${header.length}`);
    }
    const m = decoded[r];
    // logTime null: a live receiver's messages, whose reception times are its own.
    const logTime = m.logTime === null ? null : m.logTime.toString();
    if (logTime !== null && row[0] !== logTime) {
      fail(`${tool}: ${topic} row ${rowNumber} column recv_time_ns: ${source} ${logTime}, csv ${showCell(row[0])}`);
    }
    const leaves = flatten(m.value, "", new Map());
    csvColumns.forEach((column, c) => {
      const v = leaves.get(column);
      if (!cellMatches(v, row[c + 1])) {
        fail(`${tool}: ${topic} row ${rowNumber} column ${column}: ${source} ${show(v)}, csv ${showCell(row[c + 1])}`);
      }
    });
  });
  return `${tool}: ${topic}: ${data.length} rows x ${header.length} columns equal`;
}
