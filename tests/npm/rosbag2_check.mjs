#!/usr/bin/env node
// rosbag2_check: an independent check of a rosbag2 sqlite3 bag written by corvus, with readers we
// did not write: Foxglove's rosbag2 reader (@foxglove/rosbag2) on its sql.js backend
// (@foxglove/rosbag2-web: SQLite compiled to wasm, nothing native), @foxglove/ros2idl-parser and
// @foxglove/rosmsg2-serialization.
//
//   node tests/npm/rosbag2_check.mjs BAG_DIR [--csv TOPIC CSVFILE]...
//
// 1. Reads BAG_DIR/metadata.yaml (the reader's YAML parser) and opens every file it lists with the
//    reader: topics (name, type, serialization format, offered QoS), message counts, time range.
// 2. Through the same sql.js module, the tables the reader does not read: schema (schema_version
//    must be 4), metadata (one row, the bag's metadata) and message_definitions (a ros2idl row for
//    every topic type, every IDL preceded by a line of 80 '=' and "IDL: pkg/msg/Type").
// 3. Iterates every message with the reader (raw: its own decoding knows only the built-in ROS 2
//    and Foxglove types, not the bag's message_definitions) and decodes it with the ros2idl of its
//    type, rooted at the struct named as the type; the counts and times must be metadata.yaml's.
// 4. Compares each --csv TOPIC CSVFILE (what `corvus bag export` writes for TOPIC) with the
//    topic's messages in timestamp order, row by row and cell by cell (csv_compare.mjs).
// Prints one JSON summary line, then one line per CSV; on any problem one line on stderr, exit 1.
import { readFile } from "node:fs/promises";
import { createRequire } from "node:module";
import path from "node:path";

import {
  parseQosProfiles, parseYaml, QosPolicyDurability, QosPolicyReliability, Rosbag2,
} from "@foxglove/rosbag2";
import { SqliteSqljs } from "@foxglove/rosbag2-web";

import {
  CheckError, compareRows, fail, jsonReplacer, oneLine, parseArgs, readExportCsv, ros2idlDecoder,
} from "./csv_compare.mjs";

const TOOL = "rosbag2_check";
const USAGE = "usage: node rosbag2_check.mjs BAG_DIR [--csv TOPIC CSVFILE]...";
const SCHEMA_VERSION = 4;
const IDL_SEPARATOR = "=".repeat(80);

const require = createRequire(import.meta.url);

// ---- sql.js -------------------------------------------------------------------------------------

// The SQL module of the reader's backend. Its wasm is given from node_modules, not fetched.
async function initSql() {
  const wasm = require.resolve("@foxglove/sql.js/dist/sql-wasm.wasm");
  return await SqliteSqljs.Initialize({ wasmBinary: await readFile(wasm) });
}

function rows(db, query) {
  const result = db.exec(query)[0];
  if (result === undefined) return [];
  return result.values.map((values) => Object.fromEntries(result.columns.map((c, i) => [c, values[i]])));
}

function text(v) {
  return v instanceof Uint8Array ? new TextDecoder("utf-8", { fatal: true }).decode(v) : v;
}

// ---- metadata.yaml ------------------------------------------------------------------------------

function bagInfo(yamlText, where) {
  let doc;
  try {
    doc = parseYaml(yamlText);
  } catch (e) {
    fail(`${where}: not YAML: ${oneLine(e)}`);
  }
  const info = doc?.rosbag2_bagfile_information;
  if (info === undefined || info === null) fail(`${where}: no rosbag2_bagfile_information`);
  if (!Array.isArray(info.topics_with_message_count)) fail(`${where}: no topics_with_message_count`);
  const counts = new Map();
  for (const t of info.topics_with_message_count) {
    const name = t?.topic_metadata?.name;
    if (typeof name !== "string") fail(`${where}: a topics_with_message_count entry without a topic name`);
    if (counts.has(name)) fail(`${where}: topic ${name} is listed twice`);
    counts.set(name, BigInt(t.message_count ?? -1));
  }
  return { info, counts };
}

function ns(time) {
  return BigInt(time.sec) * 1000000000n + BigInt(time.nsec);
}

// "TransientLocal" -> "transient_local"
function policyName(enumeration, value) {
  const name = enumeration[value];
  return name === undefined ? String(value) : name.replace(/(?<!^)([A-Z])/g, "_$1").toLowerCase();
}

function qosSummary(profiles) {
  const join = (values) => [...new Set(values)].join("|");
  const out = { profiles: profiles.length };
  if (profiles.length > 0) {
    out.reliability = join(profiles.map((p) => policyName(QosPolicyReliability, p.reliability)));
    out.durability = join(profiles.map((p) => policyName(QosPolicyDurability, p.durability)));
  }
  return out;
}

// ---- message definitions ------------------------------------------------------------------------

// The decoder of a topic type from its message_definitions row (rosbag2's
// docs/message_definition_encoding.md, ros2idl: every IDL, the first too, after a line of 80 '='
// and a line "IDL: pkg/msg/Type"; the first is the type's own).
function makeDecoder(type, row) {
  if (row.encoding !== "ros2idl") {
    fail(`${TOOL}: ${type}: message_definitions row ${row.id} has encoding '${row.encoding}', not 'ros2idl'`);
  }
  const idl = text(row.encoded_message_definition);
  const lines = idl.split("\n");
  if (lines[0] !== IDL_SEPARATOR || lines[1] !== `IDL: ${type}`) {
    fail(
      `${TOOL}: ${type}: its ros2idl does not start with a line of 80 '=' and 'IDL: ${type}' ` +
        `(it starts ${JSON.stringify(lines.slice(0, 2).join("\n").slice(0, 100))})`,
    );
  }
  lines.forEach((line, i) => {
    if (line === IDL_SEPARATOR && !/^IDL: [A-Za-z0-9_]+\/[A-Za-z0-9_]+\/[A-Za-z0-9_]+$/.test(lines[i + 1] ?? "")) {
      fail(`${TOOL}: ${type}: its ros2idl line ${i + 2} after a line of 80 '=' is not 'IDL: pkg/msg/Type'`);
    }
  });
  return ros2idlDecoder(idl, type, `message definition ${type}`);
}

// ---- main ---------------------------------------------------------------------------------------

async function main() {
  const args = parseArgs(process.argv.slice(2));
  if (args === undefined) {
    process.stderr.write(`${USAGE}\n`);
    return 2;
  }
  const dir = args.file;

  // 1. metadata.yaml and the files it lists
  const yamlPath = path.join(dir, "metadata.yaml");
  let yamlText;
  try {
    yamlText = await readFile(yamlPath, "utf8");
  } catch (e) {
    fail(`cannot read ${yamlPath}: ${oneLine(e)}`);
  }
  const { info, counts: yamlCounts } = bagInfo(yamlText, "metadata.yaml");
  if (info.storage_identifier !== "sqlite3") {
    fail(`metadata.yaml: storage_identifier is '${info.storage_identifier}', not 'sqlite3'`);
  }
  const relativePaths = info.relative_file_paths;
  if (!Array.isArray(relativePaths) || relativePaths.length === 0) fail("metadata.yaml: no relative_file_paths");
  const files = [];
  for (const relative of relativePaths) {
    try {
      files.push({ relative, bytes: new Uint8Array(await readFile(path.join(dir, relative))) });
    } catch (e) {
      fail(`cannot read ${relative}: ${oneLine(e)}`);
    }
  }

  const SQL = await initSql();

  // 2. the tables the reader does not read, per file, through the same sql.js module
  const definitionRows = new Map(); // topic_type -> row
  let schemaVersion;
  let rosDistro;
  let metadataVersion;
  let lastDbInfo;
  files.forEach(({ relative, bytes }, f) => {
    let db;
    try {
      db = new SQL.Database(bytes);
      const schema = rows(db, "SELECT schema_version, ros_distro FROM schema");
      if (schema.length !== 1) fail(`${relative}: ${schema.length} rows in table schema`);
      if (schema[0].schema_version !== SCHEMA_VERSION) {
        fail(`${relative}: schema_version is ${schema[0].schema_version}, not ${SCHEMA_VERSION}`);
      }
      schemaVersion = schema[0].schema_version;
      rosDistro = schema[0].ros_distro;

      const metadata = rows(db, "SELECT metadata_version, metadata FROM metadata");
      if (metadata.length !== 1) fail(`${relative}: ${metadata.length} rows in table metadata`);
      metadataVersion = metadata[0].metadata_version;
      if (BigInt(metadataVersion) !== BigInt(info.version)) {
        fail(`${relative}: metadata_version is ${metadataVersion}, metadata.yaml has version ${info.version}`);
      }
      const inDb = bagInfo(text(metadata[0].metadata), `${relative}: table metadata`);
      if (f === files.length - 1) lastDbInfo = { relative, ...inDb }; // the whole bag's, as metadata.yaml
      const fileCount = rows(db, "SELECT count(*) AS n FROM messages")[0].n;
      const said = info.files?.[f];
      if (said !== undefined && (said.path !== relative || BigInt(said.message_count) !== BigInt(fileCount))) {
        fail(`${relative}: ${fileCount} messages, metadata.yaml files[${f}] says ${said.path}: ${said.message_count}`);
      }

      for (const row of rows(db, "SELECT id, topic_type, encoding, encoded_message_definition FROM message_definitions")) {
        const seen = definitionRows.get(row.topic_type);
        if (seen !== undefined && (f === seen.file || text(seen.encoded_message_definition) !== text(row.encoded_message_definition))) {
          fail(`${TOOL}: ${row.topic_type}: two rows in message_definitions (${seen.relative} ${seen.id}, ${relative} ${row.id})`);
        }
        definitionRows.set(row.topic_type, { ...row, file: f, relative });
      }
    } catch (e) {
      if (e instanceof CheckError) throw e;
      fail(`${relative}: sql.js: ${oneLine(e)}`);
    } finally {
      db?.close();
    }
  });

  // 1. (cont.) the reader
  const bag = new Rosbag2(files.map(({ bytes }) => new SqliteSqljs(bytes)));
  let topics;
  let readerCounts;
  let timeRange;
  try {
    await bag.open();
    topics = await bag.readTopics();
    readerCounts = await bag.messageCounts();
    timeRange = await bag.timeRange();
  } catch (e) {
    fail(`rosbag2 reader: ${oneLine(e)}`);
  }
  const topicByName = new Map();
  for (const t of topics) {
    if (topicByName.has(t.name)) fail(`topic ${t.name} is in table topics twice`);
    topicByName.set(t.name, t);
  }
  const yamlTopics = new Map(info.topics_with_message_count.map((t) => [t.topic_metadata.name, t.topic_metadata]));
  for (const t of topics) {
    const m = yamlTopics.get(t.name);
    if (m === undefined) fail(`topic ${t.name} (${t.type}) is not in metadata.yaml's topics_with_message_count`);
    if (m.type !== t.type || m.serialization_format !== t.serializationFormat) {
      fail(`topic ${t.name}: the bag has ${t.type} (${t.serializationFormat}), metadata.yaml ${m.type} (${m.serialization_format})`);
    }
    if (JSON.stringify(parseQosProfiles(m.offered_qos_profiles ?? "[]")) !== JSON.stringify(t.offeredQosProfiles)) {
      fail(`topic ${t.name}: its offered_qos_profiles in metadata.yaml are not those of table topics`);
    }
    if (t.serializationFormat !== "cdr") fail(`topic ${t.name} has serialization format '${t.serializationFormat}', not 'cdr'`);
  }
  for (const name of yamlTopics.keys()) {
    if (!topicByName.has(name)) fail(`metadata.yaml lists topic ${name}, which is not in the bag`);
  }

  // Every topic's type has its definition.
  const decoders = new Map(); // type -> decoder
  for (const t of topics) {
    if (decoders.has(t.type)) continue;
    const row = definitionRows.get(t.type);
    if (row === undefined) fail(`${TOOL}: ${t.type}: no row in message_definitions (type of topic ${t.name})`);
    decoders.set(t.type, makeDecoder(t.type, row));
  }

  // 3. every message, through the reader, decoded
  const decodedByTopic = new Map(topics.map((t) => [t.name, []]));
  let n = 0;
  let order = 0;
  let min;
  let max;
  try {
    for await (const m of bag.readMessages({ rawMessages: true })) {
      const logTime = ns(m.timestamp);
      const { reader } = decoders.get(m.topic.type);
      let value;
      try {
        value = reader.readMessage(m.data);
      } catch (e) {
        fail(`${m.topic.name} message at ${logTime}: cdr does not decode as ${m.topic.type}: ${oneLine(e)}`);
      }
      const trailing = m.data.byteLength - reader.lastReadByteLength();
      if (trailing > 3) {
        fail(
          `${m.topic.name} message at ${logTime}: ${m.topic.type} decodes ` +
            `${reader.lastReadByteLength()} of its ${m.data.byteLength} bytes`,
        );
      }
      decodedByTopic.get(m.topic.name).push({ logTime, value, order: order++ });
      if (min === undefined || logTime < min) min = logTime;
      if (max === undefined || logTime > max) max = logTime;
      ++n;
    }
  } catch (e) {
    if (e instanceof CheckError) throw e;
    fail(`rosbag2 reader: reading the messages: ${oneLine(e)}`);
  }

  // The counts: read, counted by the reader, in metadata.yaml.
  for (const t of topics) {
    const read = decodedByTopic.get(t.name).length;
    const counted = readerCounts.get(t.name) ?? 0;
    const said = yamlCounts.get(t.name);
    if (counted !== read) fail(`topic ${t.name}: the reader counts ${counted} messages and reads ${read}`);
    if (said !== BigInt(counted)) {
      fail(`topic ${t.name}: ${counted} messages, metadata.yaml topics_with_message_count says ${said}`);
    }
  }
  if (BigInt(n) !== BigInt(info.message_count)) fail(`${n} messages, metadata.yaml message_count says ${info.message_count}`);
  // The last file's table metadata: the counts of metadata.yaml.
  if (lastDbInfo.info.message_count !== info.message_count) {
    fail(`${lastDbInfo.relative}: table metadata has message_count ${lastDbInfo.info.message_count}, metadata.yaml ${info.message_count}`);
  }
  for (const [name, count] of yamlCounts) {
    if (lastDbInfo.counts.get(name) !== count) {
      fail(`${lastDbInfo.relative}: table metadata counts ${lastDbInfo.counts.get(name)} messages of ${name}, metadata.yaml ${count}`);
    }
  }
  // The times: the reader's range, the messages', metadata.yaml's (starting_time, duration).
  let start = 0n;
  let end = 0n;
  if (n > 0) {
    start = ns(timeRange[0]);
    end = ns(timeRange[1]);
    if (start !== min || end !== max) fail(`the reader's time range is [${start}, ${end}], the messages' [${min}, ${max}]`);
    const yamlStart = BigInt(info.starting_time?.nanoseconds_since_epoch ?? -1);
    const yamlEnd = yamlStart + BigInt(info.duration?.nanoseconds ?? -1);
    if (yamlStart !== start || yamlEnd !== end) {
      fail(`metadata.yaml's time range (starting_time, + duration) is [${yamlStart}, ${yamlEnd}], the messages' [${start}, ${end}]`);
    }
  }
  await bag.close();

  const summary = {
    storage: info.storage_identifier,
    files: files.map((f) => f.relative),
    schema_version: schemaVersion,
    ros_distro: rosDistro,
    metadata_version: metadataVersion,
    definitions: definitionRows.size,
    messages: n,
    start_ns: start,
    end_ns: end,
    topics: topics.map((t) => ({
      name: t.name,
      type: t.type,
      format: t.serializationFormat,
      count: decodedByTopic.get(t.name).length,
      qos: qosSummary(t.offeredQosProfiles),
    })),
  };
  process.stdout.write(`${JSON.stringify(summary, jsonReplacer)}\n`);

  // 4. the CSVs: `corvus bag export` writes a topic's messages by timestamp, equal ones in the
  //    order they were written (ORDER BY timestamp, id), the order the reader reads them in.
  for (const { topic, path: csvPath } of args.csvs) {
    const t = topicByName.get(topic);
    if (t === undefined) fail(`${TOOL}: ${topic}: no topic of that name in the bag`);
    const csv = await readExportCsv(TOOL, topic, csvPath);
    const decoded = [...decodedByTopic.get(topic)].sort((x, y) =>
      x.logTime < y.logTime ? -1 : x.logTime > y.logTime ? 1 : x.order - y.order,
    );
    process.stdout.write(`${compareRows(TOOL, "bag", topic, csv, decoders.get(t.type), decoded)}\n`);
  }
  return 0;
}

main().then(
  (code) => {
    process.exitCode = code;
  },
  (e) => {
    const message = oneLine(e);
    const dir = process.argv[2] ?? "";
    process.stderr.write(`${message.startsWith(`${TOOL}: `) ? message : `${TOOL}: ${dir}: ${message}`}\n`);
    process.exitCode = 1;
  },
);
