#!/usr/bin/env node
// mcap_check: an independent check of an MCAP file written by corvus, with readers we did not
// write (@mcap/core, @foxglove/ros2idl-parser, @foxglove/rosmsg2-serialization, @foxglove/wasm-zstd).
//
//   node tests/npm/mcap_check.mjs FILE.mcap [--csv TOPIC CSVFILE]...
//
// 1. Streams every record of the file (McapStreamReader, CRCs validated) and counts them by opcode;
//    checks the data section CRC of the DataEnd record.
// 2. Reads it again through the summary section (McapIndexedReader: chunk indexes, message
//    indexes, statistics): the messages must be those of the stream, in non-decreasing log time,
//    and the Statistics record must count them (and the chunks, channels, schemas) right.
// 3. Decodes every message with its channel's ros2idl schema (cdr messages only).
// 4. Compares each --csv TOPIC CSVFILE (what `corvus bag export` writes for TOPIC) with the
//    topic's messages, row by row and cell by cell.
// Prints one JSON summary line, then one line per CSV; on any problem one line on stderr, exit 1.
import { open, readFile } from "node:fs/promises";

import { crc32 } from "@foxglove/crc";
import zstd from "@foxglove/wasm-zstd";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";

import {
  CheckError, compareRows, fail, jsonReplacer, oneLine, parseArgs, readExportCsv, ros2idlDecoder,
} from "./csv_compare.mjs";

const RECORD_TYPES = [
  "Header", "Footer", "Schema", "Channel", "Message", "Chunk", "MessageIndex", "ChunkIndex",
  "Attachment", "AttachmentIndex", "Statistics", "Metadata", "MetadataIndex", "SummaryOffset",
  "DataEnd", "Unknown",
];

// ---- arguments ----------------------------------------------------------------------------------

const USAGE = "usage: node mcap_check.mjs FILE.mcap [--csv TOPIC CSVFILE]...";

// ---- pass 1: the stream -------------------------------------------------------------------------

function streamRecords(bytes, decompressHandlers) {
  const reader = new McapStreamReader({ includeChunks: true, validateCrcs: true, decompressHandlers });
  const records = {};
  const messages = []; // in file order
  const compressions = new Set();
  let dataEnd;
  const take = () => {
    for (let record; (record = reader.nextRecord()); ) {
      records[record.type] = (records[record.type] ?? 0) + 1;
      if (record.type === "Message") {
        messages.push(record);
      } else if (record.type === "Chunk") {
        compressions.add(record.compression);
      } else if (record.type === "DataEnd") {
        dataEnd = record;
      }
    }
  };
  // Fed in pieces, as a stream would be.
  const PIECE = 1 << 16;
  for (let offset = 0; offset < bytes.byteLength; offset += PIECE) {
    if (reader.done()) fail(`stream reader: ${bytes.byteLength - offset} bytes after the closing magic`);
    reader.append(bytes.subarray(offset, Math.min(offset + PIECE, bytes.byteLength)));
    take();
  }
  if (!reader.done()) {
    fail(
      `stream reader: truncated file: ${reader.bytesRemaining()} bytes left unparsed and no ` +
        `Footer with the closing magic after ${bytes.byteLength} bytes`,
    );
  }
  if (records.Header !== 1) fail(`stream reader: ${records.Header ?? 0} Header records`);
  if (dataEnd === undefined) fail("stream reader: no DataEnd record");
  return { records, messages, compressions, dataEnd };
}

// ---- pass 2: the summary and the indexes --------------------------------------------------------

function fileReadable(handle, size) {
  return {
    size: async () => BigInt(size),
    read: async (offset, length) => {
      if (offset + length > BigInt(size)) {
        throw new Error(`read of ${length} bytes at ${offset} is beyond the file's ${size} bytes`);
      }
      const out = new Uint8Array(Number(length));
      let done = 0;
      while (done < out.byteLength) {
        const { bytesRead } = await handle.read(out, done, out.byteLength - done, Number(offset) + done);
        if (bytesRead === 0) throw new Error(`short read at ${Number(offset) + done}`);
        done += bytesRead;
      }
      return out;
    },
  };
}

function messageKey(m) {
  return `${m.logTime}|${m.channelId}|${m.sequence}|${m.publishTime}|${Buffer.from(m.data).toString("base64")}`;
}

// ---- decoding -----------------------------------------------------------------------------------

// The decoder of a schema: its ros2idl text (csv_compare.mjs ros2idlDecoder), rooted at the struct
// named as the schema ("corvus/msg/Schedule").
function makeDecoder(schema) {
  if (schema.encoding !== "ros2idl") {
    fail(`schema ${schema.id} (${schema.name}) has encoding '${schema.encoding}', not 'ros2idl'`);
  }
  const text = new TextDecoder("utf-8", { fatal: true }).decode(schema.data);
  return ros2idlDecoder(text, schema.name, `schema ${schema.name}`);
}

// ---- CSV (csv_compare.mjs) ----------------------------------------------------------------------

async function compareCsv(topic, csvPath, topicMessages, decoders) {
  if (topicMessages.channels.length === 0) fail(`mcap_check: ${topic}: no channel of that topic in the MCAP file`);
  const csv = await readExportCsv("mcap_check", topic, csvPath);

  // The columns come from the topic's one schema.
  const schemaNames = new Set(topicMessages.channels.map((c) => c.schemaName));
  if (schemaNames.size !== 1) fail(`mcap_check: ${topic}: channels with different schemas: ${[...schemaNames].join(", ")}`);
  const decoder = decoders.get(topicMessages.channels[0].schemaId);
  return compareRows("mcap_check", "mcap", topic, csv, decoder, topicMessages.decoded);
}

// ---- main ---------------------------------------------------------------------------------------

async function main() {
  const args = parseArgs(process.argv.slice(2));
  if (args === undefined) {
    process.stderr.write(`${USAGE}\n`);
    return 2;
  }
  const { file } = args;

  await zstd.isLoaded;
  const decompressHandlers = {
    zstd: (buffer, size) => {
      try {
        return zstd.decompress(buffer, Number(size));
      } catch (e) {
        throw new Error(`a zstd chunk (${buffer.byteLength} -> ${size} bytes) does not decompress: ${oneLine(e)}`);
      }
    },
  };

  let bytes;
  try {
    bytes = new Uint8Array(await readFile(file));
  } catch (e) {
    fail(`cannot read ${file}: ${oneLine(e)}`);
  }

  // 1. the stream
  let stream;
  try {
    stream = streamRecords(bytes, decompressHandlers);
  } catch (e) {
    if (e instanceof CheckError) throw e;
    fail(`stream reader: ${oneLine(e)}`);
  }

  // 2. the summary and the indexes
  const handle = await open(file, "r");
  let indexed;
  const indexedMessages = [];
  try {
    try {
      indexed = await McapIndexedReader.Initialize({
        readable: fileReadable(handle, bytes.byteLength),
        decompressHandlers,
      });
      for await (const m of indexed.readMessages({ validateCrcs: true })) indexedMessages.push(m);
    } catch (e) {
      fail(`indexed reader: ${oneLine(e)}`);
    }
  } finally {
    await handle.close();
  }

  if (stream.dataEnd.dataSectionCrc !== 0) {
    const crc = crc32(bytes.subarray(0, Number(indexed.dataEndOffset)));
    if (crc !== stream.dataEnd.dataSectionCrc) {
      fail(`incorrect data section CRC ${crc} (DataEnd says ${stream.dataEnd.dataSectionCrc})`);
    }
  }

  const stats = indexed.statistics;
  if (stats === undefined) fail("no Statistics record in the summary section");
  const n = stream.messages.length;
  if (BigInt(n) !== stats.messageCount) {
    fail(`Statistics.messageCount is ${stats.messageCount}, the stream has ${n} messages`);
  }
  if (indexedMessages.length !== n) {
    const unindexed = (stream.records.Chunk ?? 0) === 0 ? " (it reads only messages in indexed chunks; the file has no chunk)" : "";
    fail(`the indexed reader read ${indexedMessages.length} messages, the stream has ${n}${unindexed}`);
  }
  for (let i = 1; i < indexedMessages.length; ++i) {
    if (indexedMessages[i].logTime < indexedMessages[i - 1].logTime) {
      fail(
        `indexed reader: message ${i} has log time ${indexedMessages[i].logTime}, before ` +
          `${indexedMessages[i - 1].logTime} of the one before it`,
      );
    }
  }
  // The same messages, whichever way they are read.
  const a = stream.messages.map(messageKey).sort();
  const b = indexedMessages.map(messageKey).sort();
  const differ = a.findIndex((k, i) => k !== b[i]);
  if (differ !== -1) fail("the indexed reader and the stream reader read different messages");

  const chunks = stream.records.Chunk ?? 0;
  if (stats.chunkCount !== chunks) fail(`Statistics.chunkCount is ${stats.chunkCount}, the file has ${chunks} chunks`);
  if (indexed.chunkIndexes.length !== chunks) {
    fail(`${indexed.chunkIndexes.length} ChunkIndex records for ${chunks} chunks`);
  }
  if (stats.channelCount !== indexed.channelsById.size) {
    fail(`Statistics.channelCount is ${stats.channelCount}, the summary has ${indexed.channelsById.size} channels`);
  }
  if (stats.schemaCount !== indexed.schemasById.size) {
    fail(`Statistics.schemaCount is ${stats.schemaCount}, the summary has ${indexed.schemasById.size} schemas`);
  }
  if (n > 0) {
    let min = stream.messages[0].logTime;
    let max = min;
    for (const m of stream.messages) {
      if (m.logTime < min) min = m.logTime;
      if (m.logTime > max) max = m.logTime;
    }
    if (stats.messageStartTime !== min || stats.messageEndTime !== max) {
      fail(
        `Statistics message times [${stats.messageStartTime}, ${stats.messageEndTime}], ` +
          `the messages' [${min}, ${max}]`,
      );
    }
  }
  const perChannel = new Map();
  for (const m of stream.messages) perChannel.set(m.channelId, (perChannel.get(m.channelId) ?? 0) + 1);
  for (const [id, count] of perChannel) {
    const said = stats.channelMessageCounts.get(id) ?? 0n;
    if (said !== BigInt(count)) {
      fail(`Statistics.channelMessageCounts[${id}] is ${said}, the channel has ${count} messages`);
    }
    if (!indexed.channelsById.has(id)) fail(`channel ${id} has messages but is not in the summary section`);
  }

  // 3. decode every message
  const decoders = new Map(); // schema id -> decoder
  const channels = [];
  for (const channel of [...indexed.channelsById.values()].sort((x, y) => x.id - y.id)) {
    if (channel.messageEncoding !== "cdr") {
      fail(`channel ${channel.id} (${channel.topic}) has message encoding '${channel.messageEncoding}', not 'cdr'`);
    }
    const schema = indexed.schemasById.get(channel.schemaId);
    if (schema === undefined) fail(`channel ${channel.id} (${channel.topic}): no schema ${channel.schemaId}`);
    if (!decoders.has(schema.id)) decoders.set(schema.id, makeDecoder(schema));
    channels.push({
      id: channel.id,
      topic: channel.topic,
      schema: schema.name,
      schemaId: schema.id,
      count: perChannel.get(channel.id) ?? 0,
      metadata: Object.fromEntries(channel.metadata),
    });
  }
  const channelById = new Map(channels.map((c) => [c.id, c]));
  const csvTopics = new Set(args.csvs.map((c) => c.topic));
  const byTopic = new Map([...csvTopics].map((t) => [t, { channels: [], decoded: [] }]));
  for (const c of channels) byTopic.get(c.topic)?.channels.push({ ...c, schemaName: c.schema });
  // In log-time order; equal log times in file order (the order they were written).
  const inLogTimeOrder = stream.messages
    .map((m, i) => ({ m, i }))
    .sort((x, y) => (x.m.logTime < y.m.logTime ? -1 : x.m.logTime > y.m.logTime ? 1 : x.i - y.i))
    .map(({ m }) => m);
  inLogTimeOrder.forEach((m, i) => {
    const channel = channelById.get(m.channelId);
    const { reader } = decoders.get(channel.schemaId);
    let value;
    try {
      value = reader.readMessage(m.data);
    } catch (e) {
      fail(`${channel.topic} message at log time ${m.logTime} (${i} in log-time order): cdr does not decode as ${channel.schema}: ${oneLine(e)}`);
    }
    const trailing = m.data.byteLength - reader.lastReadByteLength();
    if (trailing > 3) {
      fail(
        `${channel.topic} message at log time ${m.logTime}: ${channel.schema} decodes ` +
          `${reader.lastReadByteLength()} of its ${m.data.byteLength} bytes`,
      );
    }
    byTopic.get(channel.topic)?.decoded.push({ logTime: m.logTime, value });
  });

  // Every opcode's count, zeros included, in opcode order (Unknown: opcodes MCAP does not define).
  const records = {};
  for (const type of RECORD_TYPES) records[type] = stream.records[type] ?? 0;
  const summary = {
    records,
    messages: n,
    channels: channels.map(({ topic, schema, count, metadata }) => ({ topic, schema, count, metadata })),
    compression: [...stream.compressions],
  };
  process.stdout.write(`${JSON.stringify(summary, jsonReplacer)}\n`);

  // 4. the CSVs
  for (const { topic, path } of args.csvs) {
    process.stdout.write(`${await compareCsv(topic, path, byTopic.get(topic), decoders)}\n`);
  }
  return 0;
}

main().then(
  (code) => {
    process.exitCode = code;
  },
  (e) => {
    const text = oneLine(e);
    const file = process.argv[2] ?? "";
    process.stderr.write(`${text.startsWith("mcap_check: ") ? text : `mcap_check: ${file}: ${text}`}\n`);
    process.exitCode = 1;
  },
);
