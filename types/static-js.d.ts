/*
 * Types the JS modules of static/js cannot state in JSDoc: members set from outside a class
 * (the editor's panels, attached by main.js), members a class inherits from three.js (whose
 * types are not installed), and the globals the page shares with its tests' init scripts.
 * Checked by `make lint` (tsc -p jsconfig.json); never served.
 */
export {};

declare module "../static/js/app/editor.js" {
  interface Editor {
    paintPanel: import("../static/js/ui/paint-panel.js").PaintPanel;
    lightsPanel: import("../static/js/ui/lights-panel.js").LightsPanel;
    environmentPanel: import("../static/js/ui/environment-panel.js").EnvironmentPanel;
    materialPanel: import("../static/js/ui/material-panel.js").MaterialPanel;
    tradePanel: import("../static/js/ui/trade-panel.js").TradePanel;
    analysisPanel: import("../static/js/ui/analysis-panel.js").AnalysisPanel;
    finalRender: import("../static/js/ui/final-render.js").FinalRender;
    viewPaint: import("../static/js/app/view-paint.js").ViewPaint;
  }
}

declare module "../static/js/three/ndf-material.js" {
  interface NdfMaterial {
    /** three.js Material's switch: tone-map and encode to the output colour space when drawn to the screen. */
    toneMapped: boolean;
    /** The material JSON and the source `NdfMaterial.load` read it from. */
    loadedFrom?: { json: object | null; source: unknown };
  }
}

declare global {
  interface Window {
    /** The test hook (testhook.js). */
    ndfshade?: object;
    /** A canvas size [w, h] a test fixes before the page loads. */
    ndfshadeCanvasSize?: unknown;
    /** A test's init script: start under lights only, without the default environment. */
    ndfshadeLightsOnly?: boolean;
  }
}
