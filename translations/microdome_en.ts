<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE TS>
<TS version="2.1" language="en" sourcelanguage="en">
<context>
    <name>QObject</name>
    <message>
        <source>cancelled; the session is valid</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 s</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 min</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 h</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 conditions captured (%2 already done), %3 frames in %4 s</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>cancelled; the capture can be resumed</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Basis %1</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>main</name>
    <message>
        <source>MicroDome Studio: capture and inspect microscale reflectance and normals.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open the session folder SESSION.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>User interface language (en, de); default: the system&apos;s.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Render the window once the 3D view has painted, save it to FILE (PNG) and exit.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Read and write the settings in FILE (INI) instead of the user&apos;s.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>A session folder to open (like --open).</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>microdome-studio: no display found (DISPLAY and WAYLAND_DISPLAY are not set).
The studio needs a graphical session. For headless work use the command-line tool
`microdome` (run `microdome --help`; e.g. `microdome session check DIR`).
To run the studio without a screen: `xvfb-run -a microdome-studio`.
</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Show FILE (OpenEXR, PNG, TIFF, JPEG) in the Image panel.</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::CoreText</name>
    <message>
        <source>cross-validation error rose at iteration %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>reached the iteration limit</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>reading and initialising: tile %1 of %2</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>choosing K: trying K = %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>choosing K: looking for small materials</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>deciding whether to model stray light</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>iteration %1: tile %2 of %3</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>fit done</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>SH normals: rows %1 of %2</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>SH normals: done</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>photometric stereo: rows %1 of %2</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Poisson solve (DCT)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>bilateral re-weighting</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>masked solve</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>done</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>cancelled; the session is valid</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>operation cancelled</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>last entry incomplete (interrupted write); ignored</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>missing: the record of the frames and HDR images written is lost, so none can be checked</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>the journal records this frame but the file is missing</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>the journal records this HDR image but the file is missing</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>temporary file left by an interrupted write (safe to delete)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>file not found</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>image is %1 x %2 but the camera is %3 x %4</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::exporting::OptionDecl</name>
    <message>
        <source>Format</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Map</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Basis</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Decimation</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Vertical exaggeration</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Image</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Tile size</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Tile overlap</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Tile format</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Light azimuth (deg)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Light elevation (deg)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>PTM lights</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::studio</name>
    <message>
        <source>ball</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>edge</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>edge %1°</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>LED positions, seen from above</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>x (mm)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>y (mm)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>nominal</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>measured</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>LED intensity (relative)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>LED</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>intensity</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>R</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>G</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>B</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>ΔE00 per patch</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>patch</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>ΔE00</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>target 2</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>MTF per channel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>frequency (cycles/pixel)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>MTF</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>MTF50</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Stray light against the LED&apos;s zenith angle</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>zenith angle (deg)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>scattered / direct</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>model</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>LEDs located</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>mean shift from nominal</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>tilt from the camera axis</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>LEDs measured</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>intensity spread</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>matrix diagonal</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>space</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>PSF sigma %1</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::studio::CalibrationOverlay</name>
    <message>
        <source>No capture yet</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::studio::CalibrationPartPage</name>
    <message>
        <source>Target: %1. Calibration folder: %2</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>(%1)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Capture</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Redo</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Accept</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Use the %1 capture</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Skip this part</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Live view</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The live view is not part of this build.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Result</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Could not accept: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Accepted: the %1 section is in the calibration.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Capture again when the target is in place.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Capturing...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Calibrating %1...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1: %2</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>detection</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>all-on image</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>warning: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Done. Accept the result, or Redo the capture.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Failed: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Calibrate</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::studio::CalibrationSummaryPage</name>
    <message>
        <source>Summary</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Section</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Figure</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Previous</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>This calibration</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Apply to the open session</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Reference it from the rig file</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Applied to the open session.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The rig file %1 references this calibration.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The previous calibration could not be read: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Calibration: %1 (revision %2).</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Compared with %1 (revision %2).</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>There is no previous calibration to compare with.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Accepted: %1.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Not calibrated in this run: %1.</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::studio::CalibrationWizard</name>
    <message>
        <source>Calibrate the rig</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Capturing %1 (%2 of %3)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The simulated rig places the %1 on the stage for you...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The simulated rig has placed the %1 on the stage.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The simulated rig could not place the %1: %2</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Another part is running.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Unknown part %1.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The capture could not start.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The capture was cancelled.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The capture failed: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>There is no result to accept.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>No session is open.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The open session is read-only.</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::studio::CapturePanel</name>
    <message>
        <source>New Capture Session Folder</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Rig File</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Rig files (*.json)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Capture Plan</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Capture plans (*.json)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The plan cannot be read: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message numerus="yes">
        <source>%n condition(s), about %1 at real timing</source>
        <translation type="unfinished">
            <numerusform></numerusform>
            <numerusform></numerusform>
        </translation>
    </message>
    <message>
        <source>A capture is already running.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Choose an output folder for the new session.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 already exists; a capture writes a new folder.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Starting the capture...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>starting</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The capture could not start.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Cancelling at the next frame...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>pending</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>metering</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>capturing</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>merging</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>done</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>failed</source>
        <translation type="unfinished"></translation>
    </message>
    <message numerus="yes">
        <source>Capturing %n condition(s) into %1</source>
        <translation type="unfinished">
            <numerusform></numerusform>
            <numerusform></numerusform>
        </translation>
    </message>
    <message>
        <source>%1 of %2 conditions</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>ETA %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>paused</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1, %2 µs</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Paused.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Paused: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Resumed.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Capture done: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>cancelled</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Capture cancelled; it can be resumed.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Capture failed: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Setup</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Capture options</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Rig:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Simulated rig (default)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Rig file…</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Plan:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Standard</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Plan file…</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Output folder:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>a new session folder</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Choose the new session folder</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Sample name:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Description:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Time scale:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Simulated rig only: every device wait times this factor (1 = real timing, 0 = none)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Start</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Pause</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Resume</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Cancel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Resume capture</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Continue the open session&apos;s interrupted capture from its journal</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>#</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Condition</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Status</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The last captured frame</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::studio::DeviceHost</name>
    <message>
        <source>the dome is not connected</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>autofocus is running; cancel it first</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>the stage is not connected</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>the stage is still moving; stop it first</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>this stage has no speed setting</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>the camera is not connected</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>autofocus needs the camera connected</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>autofocus needs the stage connected</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>the stage is still moving</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::studio::DevicePanel</name>
    <message>
        <source>in use by the capture</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Rig: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>simulated (default)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Reconnect</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>disconnected</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>idle</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>busy</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>error</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>All on</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>All off</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Click an LED in the Dome view to light it alone.</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::studio::ExportDialog</name>
    <message>
        <source>Export</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Browse…</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Save to</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Cancel export</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Report folder</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Export to</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Choose where to save the export.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Exporting…</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>An export is running: cancel it first.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Export cancelled.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Wrote %1</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::studio::FocusStackDialog</name>
    <message>
        <source>Open Focus Stack</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>A fusion is running; cancel it first.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Cannot open the focus stack: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message numerus="yes">
        <source>%1 (%n slice(s))</source>
        <translation type="unfinished">
            <numerusform></numerusform>
            <numerusform></numerusform>
        </translation>
    </message>
    <message>
        <source>Fusing…</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fusion cancelled.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fusion failed: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fused</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Depth</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Depth (stage Z where each pixel is sharpest): %1 (dark) to %2 (bright)</source>
        <translation type="unfinished"></translation>
    </message>
    <message numerus="yes">
        <source>All in focus: %1 × %2 px from %n slice(s)</source>
        <translation type="unfinished">
            <numerusform></numerusform>
            <numerusform></numerusform>
        </translation>
    </message>
    <message>
        <source>Fused in %1 s (read %2, align %3, fuse %4 s).</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Against the simulated truth: %1 dB PSNR</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>, depth RMSE %1.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Click a pixel for its focus curve.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>fused depth</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Z (µm)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>focus measure / its peak</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Pixel (%1, %2): sharpest at %3, confidence %4 (measures over %5 × %5 px)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Focus Stack</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open Stack…</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>A folder with stack.json (microdome focus stack, or a tall-sample capture&apos;s focus/stack)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fuse</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Cancel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Align slices</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fit a magnification and shift between neighbouring slices (off: the slices as they are)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>No stack open.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>All in focus</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Click a pixel of either image for its focus curve.</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::studio::MainWindow</name>
    <message numerus="yes">
        <source>The session has %n problem(s); see the Session panel.</source>
        <translation>
            <numerusform>The session has %n problem; see the Session panel.</numerusform>
            <numerusform>The session has %n problems; see the Session panel.</numerusform>
        </translation>
    </message>
    <message>
        <source>&amp;File</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Edit</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;View</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Help</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open &amp;Recent</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;New Session...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Create a new session folder with the default dome</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Open Session...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open a session folder</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Close Session</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open &amp;Image...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Quit</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Clear Recent Sessions</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Undo %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Undo</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Redo %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Redo</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Re&amp;name Sample...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Sample &amp;Description...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Reset Layout</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;About MicroDome</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>About &amp;Qt</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Session</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Capture</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Dome</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Image</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fit Inspector</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Log</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>(none)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open Session</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Could not open the session:
%1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Could not open %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>New Session</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Could not create the session:
%1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>No HDR image for %1 yet.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>MicroDome Studio</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 — MicroDome Studio</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>No session open</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Session: %1%2</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source> (read-only)</source>
        <translation type="unfinished"></translation>
    </message>
    <message numerus="yes">
        <source>%n warning(s)</source>
        <translation>
            <numerusform>%n warning</numerusform>
            <numerusform>%n warnings</numerusform>
        </translation>
    </message>
    <message numerus="yes">
        <source>%n error(s)</source>
        <translation>
            <numerusform>%n error</numerusform>
            <numerusform>%n errors</numerusform>
        </translation>
    </message>
    <message>
        <source>&lt;h3&gt;MicroDome Studio&lt;/h3&gt;&lt;p&gt;Captures microscale reflectance (SVBRDF) and normals with a microscope camera, a hemispherical LED dome and a Z stage, after Nam et al., SIGGRAPH Asia 2016.&lt;/p&gt;&lt;p&gt;Built with:&lt;/p&gt;</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>About MicroDome</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>New Session Folder</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Sample name:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open Session Folder</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open Image</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Rename Sample</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Sample Description</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Description:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1: starting</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1: %2 %</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 s left</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 min left</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Process</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Compute &amp;Normals</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>SH or photometric-stereo normals from the HDR images (microdome normals)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Fit SVBRDF...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Basis BRDFs, weights and refined normals (microdome fit)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Resume Fit</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Continue an interrupted fit from its last kept iteration (microdome fit --resume)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Integrate &amp;Height</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Height in micrometres from the normals (microdome integrate)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Cancel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Stop the running step; the session stays valid</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Quit</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 is still running. Stop it and quit? The session stays valid.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Normals</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fit</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Resumed fit</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Height</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 done: %2</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 cancelled; the session is valid.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 failed: %2</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Tools</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Calibrate Rig...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Light positions, stage normal, intensities, colour, resolution and stray light, part by part (the calibration wizard)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open &amp;Focus Stack...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fuse a focus stack folder (stack.json): the all-in-focus image, the depth map and a pixel&apos;s focus curve</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Devices</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Stage</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Resume Capture</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The capture of this session is incomplete. Resume it now on its rig?</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Capture done: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Capture cancelled; it can be resumed.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Capture failed: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>A capture is running. Stop it and quit? It can be resumed later.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Pixel (%1, %2) is inspected in the Fit Inspector tab.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Could not open the image:
%1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Show an image (OpenEXR, PNG, TIFF, JPEG) in the Image panel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 is running on %2.
Cancel it before opening %3, or keep it running? A cancelled step leaves its session valid (a fit can be resumed).</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Cancel %1 and Open</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Keep It Running and Open</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>This session has no interrupted fit to resume; Process ▸ Fit SVBRDF... fits it again.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 normals in %2 s</source>
        <translation type="unfinished"></translation>
    </message>
    <message numerus="yes">
        <source>K = %1, %n iteration(s); %2</source>
        <translation type="unfinished">
            <numerusform></numerusform>
            <numerusform></numerusform>
        </translation>
    </message>
    <message>
        <source>results/height_um.exr written</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Session in Use</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 did not start: %2
Wait until that step has finished (or stop it), then try again.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Images (*.exr *.png *.tif *.tiff *.jpg *.jpeg);;OpenEXR images (*.exr);;All files (*)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&amp;Export...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Export maps, meshes, glTF, PTM, DeepZoom tiles or an HTML report of the session</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Height view</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Basis BRDFs</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Mosaic</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>A mosaic capture is running. Stop it and quit? The mosaic can be resumed later.</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::studio::MosaicCaptureRunner</name>
    <message>
        <source>%1 tiles captured (%2 already complete), %3 frames in %4 s</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>cancelled; the mosaic can be resumed</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::studio::MosaicPanel</name>
    <message>
        <source>%1 s</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 min</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 h</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Overview Image</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Images (*.exr *.png *.tif *.tiff *.jpg *.jpeg)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>New Mosaic Folder</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open Mosaic</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The rig file cannot be read: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Could not open the overview image: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Overview %1 covers x %2 to %3 mm, y %4 to %5 mm.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Rectangle</source>
        <translation type="unfinished"></translation>
    </message>
    <message numerus="yes">
        <source>Polygon of %n vertices</source>
        <translation>
            <numerusform>Polygon of %n vertex</numerusform>
            <numerusform>Polygon of %n vertices</numerusform>
        </translation>
    </message>
    <message>
        <source>%1: x %2 to %3 mm, y %4 to %5 mm</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Draw the region with the Rectangle or Polygon tool.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>No plan: see the message above.</source>
        <translation type="unfinished"></translation>
    </message>
    <message numerus="yes">
        <source>%n tile(s) in %1 rows × %2 columns, %3 mm of travel (serpentine %4 mm), about %5 on this rig</source>
        <translation>
            <numerusform>%n tile in %1 rows × %2 columns, %3 mm of travel (serpentine %4 mm), about %5 on this rig</numerusform>
            <numerusform>%n tiles in %1 rows × %2 columns, %3 mm of travel (serpentine %4 mm), about %5 on this rig</numerusform>
        </translation>
    </message>
    <message>
        <source>Draw a region first.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The plan is not valid: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Choose a folder for the new mosaic.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Could not create the mosaic: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Could not open the mosaic: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Mosaic %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The mosaic is being captured; cancel the capture first.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>No mosaic is open: plan a new one below, or open a mosaic folder.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Could not read the mosaic: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 is only planned: create the mosaic and capture it first.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 has no session yet.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The session of %1 is missing (%2): the journal says it was captured.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>No DeepZoom pyramid in %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>DeepZoom: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The pyramid&apos;s tiles cannot be read.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open or create a mosaic first.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The mosaic is being captured already.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>tile %1 of %2</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>moving</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>focusing</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>capturing</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>ETA %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>paused</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Paused.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Paused: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Resumed.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>starting</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Starting the mosaic capture...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The mosaic capture could not start.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>done</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Mosaic captured: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>cancelled</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Mosaic capture cancelled; it can be resumed with Capture.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>failed</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Mosaic capture failed: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Cancelling at the next frame...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The mosaic capture is not part of this build (devices/mosaic).</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 × %2 px at %3 µm/px: a field of %4 × %5 mm</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The mosaic capture (devices/mosaic) is not part of this build; use `microdome mosaic capture`.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Mosaic</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open Mosaic...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open a mosaic folder (mosaic.json): its tiles coloured by their state</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>New Plan</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Close the mosaic and plan a new one from its settings</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Capture</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Pause</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Resume</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Cancel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Plan</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Tile:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Stage travel:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>X from</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>X to</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Y from</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Y to</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Region:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Select</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Click a tile to select it, double-click to open its session; drag to pan, wheel to zoom</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Drag a rectangle over the stage travel or the overview</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Polygon</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Click each vertex; double-click, Enter or a click on the first vertex closes it</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fit</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Show the whole travel and plan</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Overview...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Show an image under the plan (fitted into the stage travel)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Overlap:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The part of the field neighbouring tiles share, on each axis</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Order:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Serpentine rows</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Shortest travel (2-opt)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Focus:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Autofocus per tile</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Focus map</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fixed Z</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fixed: every tile&apos;s Z; autofocus: where each tile&apos;s search starts</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>x,y,z; x,y,z; ... (mm, mm, µm)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The measured focus points the map is interpolated from</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Folder:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>a new mosaic folder</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Choose the new mosaic folder</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Create</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Write the plan into a new mosaic folder (mosaic.json)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Stitched result</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open in Height View</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open MOSAIC/stitched as the studio&apos;s session: its heights in the Height view</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Show under the Tiles</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The stitched preview as the overview, at the canvas&apos;s place in mm</source>
        <translation type="unfinished"></translation>
    </message>
    <message numerus="yes">
        <source>and %n more tile(s) with problems</source>
        <translation>
            <numerusform>and %n more tile with problems</numerusform>
            <numerusform>and %n more tiles with problems</numerusform>
        </translation>
    </message>
</context>
<context>
    <name>md::studio::StagePanel</name>
    <message>
        <source>Focus: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The devices are in use by the capture.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Autofocus is already running.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Autofocus needs the rig&apos;s camera and stage connected (Devices panel).</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The stage is still moving.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Stopped at %1.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Error: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>no Device panel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>in use by the capture</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>not connected</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>the rig has no stage</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>autofocus</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>moving</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>disconnected</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>idle</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>busy</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>error</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Z = %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Z = —</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Limits %1 … %2</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Focus: not measured yet (a frame is grabbed and measured in the devices thread).</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Focus (%1, whole frame): %2 at Z = %3</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Autofocus: frame %1 of at most %2, Z = %3</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Autofocus searches ±%1 around Z with at most %2 frames and leaves the stage at the focus.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Best focus at Z = %1 after %2 frames (%3 s; depth of field %4); the stage is there.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Autofocus cancelled after %1 frames, at Z = %2.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Autofocus failed: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Position</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Move</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Jog by %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Go to</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Go</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Home</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Stop</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Speed</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Page Up / Page Down: ±1 µm; with Shift ±10 µm, with Ctrl ±100 µm.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Focus</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Measure</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>after each move</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Autofocus</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Cancel</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::studio::StudioDocument</name>
    <message>
        <source>No session is open.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The session %1 is read-only; it cannot be edited.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Rename sample to &quot;%1&quot;</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Edit sample description</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Set sample %1</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::svbrdf::FitOptionDecl</name>
    <message>
        <source>number of bases; auto: the smallest K whose 10-fold cross-validation error is within 3 % of the best, plus a basis for a small material</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Bases</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Number of bases</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>largest K tried by --k auto</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Largest K tried</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>--k auto also looks for materials too small to move the global CV error: the poorly explained pixels, if at least this share of the sample, get a basis when it halves their error (0 = off)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Small materials from</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>alternating iterations at most (the fit stops earlier when the CV error rises)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Iterations at most</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>lights left out of the whole fit, for the held-out error figures</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Evaluation</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Held-out lights</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>random seed: held-out lights, folds, pixel samples</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Random seed</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>refine the normals per pixel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Normals</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Refine the normals per pixel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>moving a normal this many degrees from its measured start costs the pixel&apos;s whole starting misfit (0 = no prior)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Prior width</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>with the SH and PS maps: a pixel&apos;s prior width is at least this factor times the angle between the two maps there (0: the same width everywhere)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Prior spread (two maps)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>with the PS map alone: a pixel&apos;s prior width is at least this many degrees times the PS fit&apos;s relative residual there (0: the same width)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Prior from the PS residual</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>start from the per-pixel weighted mean of results/normals_sh.exr and normals_ps.exr when both exist (off: the SH normals alone)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Start from the SH and PS normals</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>with both maps: a pixel&apos;s SH normal replaces the mean where it explains the data at least this fraction better (1 = never)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>SH choice margin</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>with both maps: the PS normal&apos;s largest share of the mean, where its Lambertian residual is low (0 = SH alone)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>PS share at most</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>an observation below this fraction of its prediction is taken for a shadow and left out (0 = no such test)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Model</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Shadow ratio</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>leave out the LEDs the relief of the fitted normals hides from each pixel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Cast shadows</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>with --cast-shadows on: the shadow-ratio test only for the LEDs less than this many degrees above the fitted relief&apos;s horizon (0: for all LEDs)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Ratio test near the horizon</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>automatic (where it lowers the error)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>on</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>off</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>model the dome&apos;s stray light; auto: when it lowers the CV error on the sample by over 1 %</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Stray light</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>one NDF per basis (the paper&apos;s model) or one per colour channel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>NDF</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>one per basis (the paper)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>one per colour channel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>one constant Fresnel colour per basis (the paper&apos;s model) or that colour times 1 + s (1 - cos theta_d), s fitted per basis</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fresnel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>one colour per basis (the paper)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>rising with the angle between light and half vector</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::widgets::BasisLobeView</name>
    <message>
        <source>BRDF (1/sr)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>light %1° from the normal, azimuth %2°; peak %3 /sr</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::widgets::BrdfColumn</name>
    <message>
        <source>135° slice (light at 45°, green)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>view angle (°)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>BRDF (1/sr)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Diffuse albedo %1, %2, %3
Specular %4
Fresnel %5, %6, %7
θh–θd image: φd = 90°, log colour over 3 decades</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::widgets::BrdfPanel</name>
    <message>
        <source>The light&apos;s angle from the normal</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The light&apos;s azimuth from +x</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Light θ</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>φ</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::widgets::DomeView</name>
    <message>
        <source>%1 of %2 LEDs lit</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::widgets::FitInspector</name>
    <message>
        <source>weights of basis %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Inspecting pixel (%1, %2)...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>basis %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>predicted</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>observed (training)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>observed (held out)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>left out (saturated, shadowed)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>luminance (DN/s)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Pixel (%1, %2): normal (%3), tilt %4°; weights %5.
Error: training %6 % (%7 values), held out %8 % (%9 values); left out: %10 saturated, %11 cast-shadowed.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open a session to inspect its SVBRDF fit.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Loading the fit...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The fit could not be loaded:
%1</source>
        <translation type="unfinished"></translation>
    </message>
    <message numerus="yes">
        <source>%n basis BRDF(s), %1 x %2 px, %3 point lights (%4 held out).</source>
        <translation>
            <numerusform>%n basis BRDF, %1 x %2 px, %3 point lights (%4 held out).</numerusform>
            <numerusform>%n basis BRDFs, %1 x %2 px, %3 point lights (%4 held out).</numerusform>
        </translation>
    </message>
    <message numerus="yes">
        <source>%n iteration(s)</source>
        <translation>
            <numerusform>%n iteration</numerusform>
            <numerusform>%n iterations</numerusform>
        </translation>
    </message>
    <message>
        <source>stopped: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 s</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Click a pixel in the Image panel to inspect it; double-click a basis for its weight map.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Bases</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Pixel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Basis</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Diffuse albedo (RGB)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Specular</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fresnel (RGB)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Lobe half width</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Dominates</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>theta_h (degrees)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>NDF D (1/sr)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Inspect</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>theta_d (degrees)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>theta_i (degrees)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>light index</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>log scale</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>relit: azimuth %1°, elevation %2°</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Rendering...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1: shown in the Image panel.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Relight</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Render</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Azimuth (from +x toward +y):</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Elevation (above the stage):</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>A distant white light of unit intensity from this direction, seen from the rig&apos;s camera; the picture opens in the Image panel.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Ground truth: %1; the fitted normal is %2° from the true one.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>training RMSE</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>10-fold CV RMSE</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>held-out RMSE</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>CV RMSE, discarded iteration</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>iteration</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>RMSE (DN/s)</source>
        <translation type="unfinished"></translation>
    </message>
    <message numerus="yes">
        <source>%n kept iteration(s)</source>
        <translation>
            <numerusform>%n kept iteration</numerusform>
            <numerusform>%n kept iterations</numerusform>
        </translation>
    </message>
    <message>
        <source>CV error of the K sweep</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>number of bases K</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>CV error</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>K was set, not chosen by cross-validation (no K sweep in fit.json)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Convergence</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>K chosen by cross-validation</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>K of the fit (small-material check)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>the K sweep&apos;s CV error is lowest at K = %1 (of %2 to %3); cross-validation chose K = %4, the smallest within %5 % of it</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>K = %1 for a material on %2 % of the pixels (its error %3 % without, %4 % with its own basis)</source>
        <translation type="unfinished"></translation>
    </message>
    <message numerus="yes">
        <source>the small-material check added %n basis(es): %1</source>
        <translation type="unfinished">
            <numerusform></numerusform>
            <numerusform></numerusform>
        </translation>
    </message>
    <message>
        <source>the fit has K = %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>This session has no SVBRDF fit yet. Fit one with Process ▸ Fit SVBRDF... (after Process ▸ Compute Normals); it is shown here when it is done.</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::widgets::FitOptionsDialog</name>
    <message>
        <source>Fit SVBRDF</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>automatic (cross-validation)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fit</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Paper&apos;s Model</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The model and protocol of Nam et al. 2016 alone: no stray-light model, no cast shadows, one prior width, one NDF and a constant Fresnel colour per basis.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>These options cannot be fitted: %1</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::widgets::HeightPanel</name>
    <message>
        <source>distance (µm)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>height (µm)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Profile</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Height</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Albedo</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Relit image</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Normal map</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Vertical exaggeration (1 = true scale)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Light azimuth (degrees from +x)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Light elevation (degrees above the sample plane)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Rotate</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Drag to turn the surface, right-drag or wheel to zoom</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Pick</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Click a point: x, y and its height in µm</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Drag a line on the surface: its heights against distance</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Top view</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Remove tilt</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fit a plane to the whole map and subtract it</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Tilt through 3 picks</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Subtract the plane through the last three picked points</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Restore</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Show the heights as loaded</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Colour</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Vertical</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Light azimuth</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>elevation</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>3D view</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Heights as loaded</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>x %1 µm, y %2 µm, height %3 µm (%4 of 3 points for a tilt)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Removed a plane tilted %1° (rms now %2 µm)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>height</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::widgets::HeightView</name>
    <message>
        <source>height (µm)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>no height map</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 x %2 px at %3 µm/px, relief %4 µm, vertical ×%5</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::widgets::ImageView</name>
    <message>
        <source>No image</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1  %2 x %3, %4 channel(s)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1  pixel (%2, %3): %4</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Radiance (sRGB)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Normals (false colour)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Auto</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>height</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1  %2 x %3; height %4 to %5</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Height (colour scale)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>EV:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Exposure in stops (EV) for radiance images</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::widgets::LiveView</name>
    <message>
        <source>%1 mm</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 µm</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Snapshot saved: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Snapshot failed: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>No open camera</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Streaming from %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Clipped: %1 %</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Focus: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Cannot show the frame: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 fps, %2 frames shown</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Dropped: %1 by the camera, %2 by the display</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>No frame to save yet</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>OpenCV could not encode %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Unknown image type &quot;%1&quot;: use .exr, .tif, .tiff or .png</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>A snapshot is still being written</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Save Snapshot</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>OpenEXR, linear float (*.exr);;TIFF, 16-bit raw counts (*.tif *.tiff);;PNG, 16-bit raw counts (*.png)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Saving %1 ...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Start</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Stop</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fit</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>1:1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Snapshot...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Start the camera&apos;s stream</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Stop the camera&apos;s stream</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Show the whole frame (double-click the picture)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>One frame pixel per screen pixel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Save the last raw frame: .exr linear float, .tif/.png 16-bit raw counts</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Show clipped</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Paint pixels at the format&apos;s maximum code in magenta</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Tenengrad (Sobel gradient energy)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Variance of the Laplacian</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Focus measure of the dashed region (default: the central quarter)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Exposure:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source> µs</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Gain:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Last frame</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>No frame: open a camera and press Start</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Wheel: zoom around the cursor; drag: pan; double-click: fit</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::widgets::LogPanel</name>
    <message>
        <source>Debug</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Info</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Warning</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Error</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Time</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Level</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Module</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Message</source>
        <translation type="unfinished"></translation>
    </message>
    <message numerus="yes">
        <source>%n warning(s)</source>
        <translation>
            <numerusform>%n warning</numerusform>
            <numerusform>%n warnings</numerusform>
        </translation>
    </message>
    <message numerus="yes">
        <source>%n error(s)</source>
        <translation>
            <numerusform>%n error</numerusform>
            <numerusform>%n errors</numerusform>
        </translation>
    </message>
    <message>
        <source>All messages</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Info and above</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Warnings and errors</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Errors only</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Filter by module or text</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::widgets::MaterialEditor</name>
    <message>
        <source>Materials</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Basis</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Weight map</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Normals</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Tiling</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Edit list</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Basis:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Colours:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Specular weight ×</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Roughness ×</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Swap with:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Brush radius (px):</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>share</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Threshold below:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Relief ×</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Smooth, sigma (px):</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Tiles:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>by</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Albedo…</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fresnel…</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Apply scales</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Swap</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Threshold</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Scale relief</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Smooth</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Flatten</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>mirrored</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Tile</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Undo</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Redo</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Save</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Undo material edit</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Redo material edit</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&lt;fit as fitted&gt;</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Drag to paint the basis&apos;s share of the weight with the brush</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Reading the fit…</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The saved edit list was not applied: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The session has no fit to edit (run Process &gt; Fit SVBRDF).</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Basis %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>No fit to edit.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>No fit: open a session with a fit.</source>
        <translation type="unfinished"></translation>
    </message>
    <message numerus="yes">
        <source>%1 x %2 pixels, %3 bases; %n edit(s)</source>
        <translation>
            <numerusform>%1 x %2 pixels, %3 bases; %n edit</numerusform>
            <numerusform>%1 x %2 pixels, %3 bases; %n edits</numerusform>
        </translation>
    </message>
    <message>
        <source>saved in %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>not saved</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Albedo of basis %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Basis %1: albedo</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fresnel colour of basis %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Basis %1: Fresnel colour</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Basis %1: specular × %2, roughness × %3</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Swap bases %1 and %2</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Basis %1: weights below %2 removed</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Relief × %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Normals smoothed (%1 px)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Normals flattened</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Tiled %1 x %2</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Basis %1: weights painted (share %2)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>No session to save the edits in.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>The edits were not saved: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Basis %1 replaced</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Other material:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Replace from another fit…</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Bases of Another Fit</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fitted bases (bases.json);;JSON files (*.json)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Basis of %1 to use:</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::widgets::MosaicView</name>
    <message>
        <source>planned</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>partial</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>failed</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>captured</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>fitted</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>missing</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>invalid</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>stage travel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>x %1 mm, y %2 mm</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 (row %2, column %3): %4
x %5 mm, y %6 mm</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::widgets::RelightCanvas</name>
    <message>
        <source>Open a session with a fit, or an RTI file (File &gt; Open RTI...), to relight it here.</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::widgets::RelightView</name>
    <message>
        <source>Environment Map</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>OpenEXR images (*.exr)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Relight</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Relit</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Specular enhancement</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Unsharp mask (luminance)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Unsharp mask (normals)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Diffuse gain</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>All bases</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Directional</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Point light</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Environment map</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Mode</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Basis</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Radius</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Light</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Distance</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Exposure</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Environment Map...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Snapshot...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Save the picture shown as PNG</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open RTI...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open a PTM or HSH RTI file made elsewhere and relight it here</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Show Session Fit</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open &amp;RTI...</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Relight a PTM (.ptm) or HSH (.rti) file in the Relight panel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Sharpen</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Gain</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Amount</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>No fit to relight: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Session fit: %1 (%2 bases)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>the session has no fit (run Process &gt; Fit SVBRDF)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Basis %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fit: %1 x %2 pixels, %3 bases</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Could not open %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>RTI file: %1 (%2 x %3, %4)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Save Snapshot</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>PNG images (*.png)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Could not write %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Open RTI</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>RTI files (*.ptm *.rti)</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::widgets::SessionPanel</name>
    <message>
        <source>point</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>pattern</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>all on</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>dark</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Could not open the session: %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>No session open.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>&lt;b&gt;%1&lt;/b&gt; — %2%3</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>(unnamed sample)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source> (read-only)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Sample</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>(unnamed)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Description</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Schema version</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Rig</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>LEDs</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Camera</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 x %2 px, %3 µm per pixel on the sample, %4x magnification, %5 bit</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Conditions</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Ground truth</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>yes (simulated session)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>no</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>LED %1</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>yes</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Overview</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Conditions (%1)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>History (%1)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Problems (%1)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Condition</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Kind</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Light</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Time (s)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Exposures (µs)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>HDR</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Step</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Time (UTC)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Version</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Parameters</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>File</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Field</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Reason</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 point lights</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>%1 directional lights</source>
        <translation type="unfinished"></translation>
    </message>
</context>
<context>
    <name>md::widgets::ThetaHThetaDImage</name>
    <message>
        <source>θh 0–90° →</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>← θd 0–90°</source>
        <translation type="unfinished"></translation>
    </message>
</context>
</TS>
