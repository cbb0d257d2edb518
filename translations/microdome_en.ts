<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE TS>
<TS version="2.1" language="en" sourcelanguage="en">
<context>
    <name>QObject</name>
    <message>
        <source>cancelled; the session is valid</source>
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
        <source>Show an OpenEXR image in the image panel</source>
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
        <source>Capture control: camera, dome and stage settings and the capture queue (comes with the capture engine).</source>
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
        <source>OpenEXR images (*.exr)</source>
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
    <message>
        <source>This session has no SVBRDF fit yet. Run `microdome fit %1` (after `microdome normals`), then reopen the session.</source>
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
        <source>chosen K</source>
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
        <source>K = %1 chosen by cross-validation among %2 to %3</source>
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
        <source>The number of basis BRDFs. Automatic: the smallest K whose 10-fold cross-validation error is within 3 % of the best, plus a basis for a small material the overall error does not show.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>At most this many alternating iterations; the fit stops earlier when the cross-validation error rises.</source>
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
        <source>Leave out the LEDs the fitted relief hides from each pixel</source>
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
    <message>
        <source>one per basis (the paper)</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>one per colour channel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Refine the normals per pixel</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>none</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Moving a normal this far from its measured start costs as much as the pixel&apos;s whole starting misfit.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Lights left out of the whole fit, for the held-out error figures.</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Bases</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Number of bases:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Largest K tried:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Iterations at most:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Model</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Stray light:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Cast shadows:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Fresnel:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>NDF:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Normals</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Prior width:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Evaluation</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Held-out lights:</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Random seed:</source>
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
        <source>Exposure (EV):</source>
        <translation type="unfinished"></translation>
    </message>
    <message>
        <source>Auto</source>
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
</TS>
