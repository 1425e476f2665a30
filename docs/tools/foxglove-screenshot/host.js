// Host for the Foxglove Studio 1.48 web bundle: the equivalent of studio-web's Root, with the
// layout storage and app settings in memory so that nothing of a previous run is remembered.
(async function main() {
  const studio = window; // the UMD bundle put its exports on window
  const h = React.createElement;

  const layoutJson = await (await fetch("/layout.json")).json();
  const now = new Date().toISOString();
  const layouts = new Map([
    [
      "tracksim",
      {
        id: "tracksim",
        name: "tracksim (docs/foxglove-layout.json)",
        permission: "CREATOR_WRITE",
        baseline: { data: layoutJson, savedAt: now },
        working: undefined,
        syncInfo: undefined,
      },
    ],
  ]);
  const layoutStorage = {
    async list() { return [...layouts.values()]; },
    async get(_ns, id) { return layouts.get(id); },
    async put(_ns, layout) { layouts.set(layout.id, layout); return layout; },
    async delete(_ns, id) { layouts.delete(id); },
    async migrateUnnamespacedLayouts() {},
    async importLayouts() {},
  };

  const settings = new Map(Object.entries({
    colorScheme: "light",
    timezone: "UTC",
    "telemetry.telemetryEnabled": false,
    "telemetry.crashReportingEnabled": false,
    "updates.enabled": false,
    hideSignInPrompt: true,
    launchPreference: "web",
    "ui.open-dialog-startup": false,
  }));
  const listeners = new Map();
  const appConfiguration = {
    get: (key) => settings.get(key),
    async set(key, value) {
      settings.set(key, value);
      for (const cb of listeners.get(key) ?? []) cb(value);
    },
    addChangeListener(key, cb) {
      if (!listeners.has(key)) listeners.set(key, new Set());
      listeners.get(key).add(cb);
    },
    removeChangeListener(key, cb) { listeners.get(key)?.delete(cb); },
  };

  studio.installDevtoolsFormatters?.();
  studio.overwriteFetch();
  await studio.waitForFonts();
  await studio.initI18n();

  const dataSources = [new studio.McapLocalDataSourceFactory(), new studio.RemoteDataSourceFactory()];
  ReactDOM.render(
    h(studio.App, {
      deepLinks: [window.location.href],
      dataSources,
      appConfiguration,
      layoutStorage,
      extensionLoaders: [],
      enableGlobalCss: true,
      enableLaunchPreferenceScreen: false,
    }),
    document.getElementById("root"),
  );
})().catch((err) => {
  console.error("host.js failed", err);
  document.body.textContent = "host.js failed: " + err;
});
