#!/usr/bin/env node
// bridge_check: `corvus bridge` seen by Foxglove's own WebSocket protocol client
// (@foxglove/ws-protocol's FoxgloveClient over the `ws` package), with messages decoded by
// Foxglove's ros2idl parser and CDR reader from the schemas the bridge advertises.
//
//   node bridge_check.mjs subscribe URL --count N --timeout S [--csv TOPIC CSVFILE]...
//       Subscribes to each --csv topic and decodes every message, until each has as many as its
//       CSV has rows (at most N; the CSVs, of a bag of the same run, appear when the run ends) or
//       S seconds passed; then compares them with the CSV row by row and cell by cell (all but
//       recv_time_ns, which is each receiver's own).
//   node bridge_check.mjs publish URL TOPIC JSON
//       Advertises TOPIC (cdr, the bridge's schema name), serializes JSON (a message of its
//       type, int64 fields as strings) with Foxglove's CDR writer and sends it once; prints the
//       status messages received within a second (none expected).
//   node bridge_check.mjs bad URL
//       Sends a set of bad client messages and prints the status message each one got.
// On any problem one line on stderr starting `bridge_check:`, exit 1.
import { MessageWriter } from "@foxglove/rosmsg2-serialization";
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

import {
  CheckError,
  compareRows,
  fail,
  oneLine,
  readExportCsv,
  ros2idlDecoder,
} from "./csv_compare.mjs";

const { FoxgloveClient } = wsProtocol;  // a CommonJS package
const TOOL = "bridge_check";

function connect(url) {
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const channels = new Promise((resolve, reject) => {
    client.on("advertise", (list) => resolve(list));
    client.on("error", (e) => reject(new CheckError(`${TOOL}: ${url}: ${oneLine(e)}`)));
    setTimeout(() => reject(new CheckError(`${TOOL}: ${url}: no advertise within 5 s`)), 5000);
  });
  return { ws, client, channels };
}

function channelOf(channels, topic) {
  const c = channels.find((ch) => ch.topic === topic);
  if (c === undefined) fail(`${TOOL}: the bridge does not advertise ${topic}`);
  if (c.encoding !== "cdr" || c.schemaEncoding !== "ros2idl")
    fail(`${TOOL}: ${topic}: encoding ${c.encoding}, schema encoding ${c.schemaEncoding}`);
  return c;
}

async function subscribe(url, args) {
  const count = Number(args[args.indexOf("--count") + 1]);
  const timeout = Number(args[args.indexOf("--timeout") + 1]) * 1000;
  const csvs = [];
  for (let i = 0; i < args.length; ++i) if (args[i] === "--csv") csvs.push([args[i + 1], args[i + 2]]);
  const { client, channels } = connect(url);
  const list = await channels;
  const bySubscription = new Map();
  const received = new Map();
  for (const [topic] of csvs) {
    const c = channelOf(list, topic);
    const decoder = ros2idlDecoder(c.schema, c.schemaName, topic);
    bySubscription.set(client.subscribe(c.id), { topic, decoder });
    received.set(topic, []);
  }
  // The CSVs are those of a bag of the same run: they appear when the run has ended.
  const { existsSync, readFileSync } = await import("node:fs");
  const rowsOf = (path) =>
    existsSync(path) ? readFileSync(path, "utf8").split("\n").filter((l) => l !== "").length - 1 : Infinity;
  await new Promise((resolve) => {
    // Done when every topic has its CSV's rows, or when the CSVs exist (the run is over) and
    // nothing has come for 2 s.
    let last = Date.now();
    client.on("message", () => {
      last = Date.now();
    });
    const done = () =>
      csvs.every(([topic, path]) => received.get(topic).length >= Math.min(count, rowsOf(path))) ||
      (csvs.every(([, path]) => rowsOf(path) !== Infinity) && Date.now() - last > 2000);
    const poll = setInterval(() => {
      if (done()) {
        clearInterval(poll);
        resolve();
      }
    }, 200);
    client.on("message", ({ subscriptionId, data }) => {
      const s = bySubscription.get(subscriptionId);
      if (s === undefined) return;
      const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
      received.get(s.topic).push({ logTime: null, value: s.decoder.reader.readMessage(bytes) });
    });
    setTimeout(() => {
      clearInterval(poll);
      resolve();
    }, timeout);
  });
  client.close();
  for (const [topic, csvPath] of csvs) {
    const s = [...bySubscription.values()].find((v) => v.topic === topic);
    const csv = await readExportCsv(TOOL, topic, csvPath);
    // A live client misses what was sent before the bridge's reader matched the writer (the
    // graph does not wait for the bridge, as it waits for launch --record's recorder): the
    // messages received must be the bag's last ones, and no more than a tenth may be missing.
    const got = received.get(topic);
    const missed = csv.data.length - got.length;
    if (missed < 0 || missed > csv.data.length / 10)
      fail(`${TOOL}: ${topic}: the bridge delivered ${got.length} messages, the bag has ${csv.data.length}`);
    const tail = { ...csv, data: csv.data.slice(missed) };
    console.log(compareRows(TOOL, "bridge", topic, tail, s.decoder, got) +
                (missed > 0 ? ` (the first ${missed} were sent before the bridge matched)` : ""));
  }
}

function bigints(value) {  // int64 fields are given as decimal strings in the JSON
  if (typeof value === "string" && /^-?\d+$/.test(value)) return BigInt(value);
  if (Array.isArray(value)) return value.map(bigints);
  if (value !== null && typeof value === "object")
    return Object.fromEntries(Object.entries(value).map(([k, v]) => [k, bigints(v)]));
  return value;
}

async function publish(url, topic, json) {
  const { client, channels } = connect(url);
  const list = await channels;
  const c = channelOf(list, topic);
  const decoder = ros2idlDecoder(c.schema, c.schemaName, topic);
  const statuses = [];
  client.on("status", (s) => statuses.push(s));
  const id = client.advertise({ topic, encoding: "cdr", schemaName: c.schemaName });
  const writer = new MessageWriter([decoder.root, ...[...decoder.byName.entries()]
    .filter(([name]) => name !== decoder.root.name)
    .map(([name, definitions]) => ({ name, definitions }))]);
  const message = bigints(JSON.parse(json));
  client.sendMessage(id, writer.writeMessage(message));
  await new Promise((resolve) => setTimeout(resolve, 1000));
  client.close();
  console.log(JSON.stringify({ published: topic, statuses }));
}

async function bad(url) {
  const { ws, client, channels } = connect(url);
  const list = await channels;
  const statuses = [];
  client.on("status", (s) => statuses.push(s.message));
  const wait = () => new Promise((resolve) => setTimeout(resolve, 300));
  const cases = [
    ["not JSON", () => ws.send("this is not json")],
    ["unknown op", () => ws.send(JSON.stringify({ op: "launchTheRocket" }))],
    ["no such channel", () => ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 7, channelId: 999 }] }))],
    ["publish to a topic not allowed", () => ws.send(JSON.stringify({ op: "advertise", channels: [{ id: 3, topic: "/fsw/config", encoding: "cdr", schemaName: "corvus/msg/FswConfig" }] }))],
    ["wrong schema", () => ws.send(JSON.stringify({ op: "advertise", channels: [{ id: 4, topic: "/ground/outage", encoding: "json", schemaName: "corvus/msg/Outage" }] }))],
    ["data on a channel not advertised", () => ws.send(Uint8Array.from([1, 9, 0, 0, 0, 1, 2, 3]))],
    ["a payload that does not decode", () => {
      ws.send(JSON.stringify({ op: "advertise", channels: [{ id: 5, topic: "/ground/outage", encoding: "cdr", schemaName: "corvus/msg/Outage" }] }));
      ws.send(Uint8Array.from([1, 5, 0, 0, 0, 0, 1, 0, 0, 42]));
    }],
  ];
  const out = [];
  for (const [name, send] of cases) {
    const before = statuses.length;
    send();
    await wait();
    out.push({ case: name, status: statuses.slice(before) });
  }
  client.close();
  console.log(JSON.stringify({ channels: list.length, cases: out }));
}

try {
  const [mode, url, ...rest] = process.argv.slice(2);
  if (mode === "subscribe") await subscribe(url, rest);
  else if (mode === "publish") await publish(url, rest[0], rest[1]);
  else if (mode === "bad") await bad(url);
  else {
    console.error("usage: node bridge_check.mjs subscribe|publish|bad URL ...");
    process.exit(2);
  }
  process.exit(0);
} catch (e) {
  console.error(e instanceof CheckError ? e.message : `${TOOL}: ${oneLine(e)}`);
  process.exit(1);
}
