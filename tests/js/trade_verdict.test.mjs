// The trade panel says in words when auto's tier misses the budget as measured here, and by how much.
import { test } from "node:test";
import assert from "node:assert/strict";
import { autoSummary, budgetVerdict } from "../../static/js/ui/trade-panel.js";

const auto = { tier: "vertex", budget_db: 40, predicted_db: { vertex: 57.3, pixel: 80 }, measured_db: {}, reason: "predicted within the budget." };
const rows = (vertexDb, pixelDb) => [
  { tier: "ndf", ms: 5, psnr: 20 }, { tier: "vertex", ms: 8, psnr: vertexDb }, { tier: "pixel", ms: 12, psnr: pixelDb }];

test("a measured miss is said in words, with the shortfall and how the next-better tier fares", () => {
  const [, vertex, pixel] = rows(36.6, 48.2);
  assert.equal(budgetVerdict(auto, vertex, pixel),
    "Budget missed as measured here: vertex is 3.4 dB short of 40 dB; pixel measures 48.2 dB here, within the budget. ");
  assert.match(autoSummary(auto, rows(36.6, 38)), /3\.4 dB short of 40 dB; pixel measures 38 dB here, also short of the budget\. predicted within/);
});

test("nothing is said when the budget is met or the tier is exact", () => {
  const [, vertex, pixel] = rows(41, 48);
  assert.equal(budgetVerdict(auto, vertex, pixel), "");
  assert.equal(budgetVerdict(auto, { tier: "vertex", ms: 8, psnr: Infinity }, pixel), "");
});
