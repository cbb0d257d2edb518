<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE TS>
<TS version="2.1" language="de" sourcelanguage="en">
<context>
    <name>QObject</name>
    <message>
        <source>cancelled; the session is valid</source>
        <translation>abgebrochen; die Sitzung ist gültig</translation>
    </message>
    <message>
        <source>%1 s</source>
        <translation>%1 s</translation>
    </message>
    <message>
        <source>%1 min</source>
        <translation>%1 min</translation>
    </message>
    <message>
        <source>%1 h</source>
        <translation>%1 h</translation>
    </message>
    <message>
        <source>%1 conditions captured (%2 already done), %3 frames in %4 s</source>
        <translation>%1 Beleuchtungen aufgenommen (%2 bereits erledigt), %3 Bilder in %4 s</translation>
    </message>
    <message>
        <source>cancelled; the capture can be resumed</source>
        <translation>abgebrochen; die Aufnahme kann fortgesetzt werden</translation>
    </message>
    <message>
        <source>Basis %1</source>
        <translation>Basis %1</translation>
    </message>
</context>
<context>
    <name>main</name>
    <message>
        <source>MicroDome Studio: capture and inspect microscale reflectance and normals.</source>
        <translation>MicroDome Studio: mikroskalige Reflektanz und Normalen erfassen und untersuchen.</translation>
    </message>
    <message>
        <source>Open the session folder SESSION.</source>
        <translation>Den Sitzungsordner SESSION öffnen.</translation>
    </message>
    <message>
        <source>User interface language (en, de); default: the system&apos;s.</source>
        <translation>Sprache der Oberfläche (en, de); Vorgabe: die des Systems.</translation>
    </message>
    <message>
        <source>Render the window once the 3D view has painted, save it to FILE (PNG) and exit.</source>
        <translation>Das Fenster darstellen, sobald die 3D-Ansicht gezeichnet ist, als FILE (PNG) speichern und beenden.</translation>
    </message>
    <message>
        <source>Read and write the settings in FILE (INI) instead of the user&apos;s.</source>
        <translation>Die Einstellungen in FILE (INI) statt in denen des Benutzers lesen und schreiben.</translation>
    </message>
    <message>
        <source>A session folder to open (like --open).</source>
        <translation>Ein zu öffnender Sitzungsordner (wie --open).</translation>
    </message>
    <message>
        <source>microdome-studio: no display found (DISPLAY and WAYLAND_DISPLAY are not set).
The studio needs a graphical session. For headless work use the command-line tool
`microdome` (run `microdome --help`; e.g. `microdome session check DIR`).
To run the studio without a screen: `xvfb-run -a microdome-studio`.
</source>
        <translation>microdome-studio: keine Anzeige gefunden (DISPLAY und WAYLAND_DISPLAY sind nicht gesetzt).
Das Studio braucht eine grafische Sitzung. Ohne Bildschirm das Kommandozeilenwerkzeug
`microdome` verwenden (`microdome --help`; z. B. `microdome session check ORDNER`).
Das Studio ohne Bildschirm starten: `xvfb-run -a microdome-studio`.
</translation>
    </message>
    <message>
        <source>Show FILE (OpenEXR, PNG, TIFF, JPEG) in the Image panel.</source>
        <translation>DATEI (OpenEXR, PNG, TIFF, JPEG) in der Bildansicht zeigen.</translation>
    </message>
</context>
<context>
    <name>md::CoreText</name>
    <message>
        <source>cross-validation error rose at iteration %1</source>
        <translation>der Kreuzvalidierungsfehler stieg in Iteration %1</translation>
    </message>
    <message>
        <source>reached the iteration limit</source>
        <translation>die Höchstzahl der Iterationen ist erreicht</translation>
    </message>
    <message>
        <source>reading and initialising: tile %1 of %2</source>
        <translation>Lesen und Initialisieren: Kachel %1 von %2</translation>
    </message>
    <message>
        <source>choosing K: trying K = %1</source>
        <translation>Wahl von K: K = %1 wird versucht</translation>
    </message>
    <message>
        <source>choosing K: looking for small materials</source>
        <translation>Wahl von K: Suche nach kleinen Materialien</translation>
    </message>
    <message>
        <source>deciding whether to model stray light</source>
        <translation>Entscheidung, ob Streulicht modelliert wird</translation>
    </message>
    <message>
        <source>iteration %1: tile %2 of %3</source>
        <translation>Iteration %1: Kachel %2 von %3</translation>
    </message>
    <message>
        <source>fit done</source>
        <translation>Fit fertig</translation>
    </message>
    <message>
        <source>SH normals: rows %1 of %2</source>
        <translation>SH-Normalen: Zeilen %1 von %2</translation>
    </message>
    <message>
        <source>SH normals: done</source>
        <translation>SH-Normalen: fertig</translation>
    </message>
    <message>
        <source>photometric stereo: rows %1 of %2</source>
        <translation>Photometrisches Stereo: Zeilen %1 von %2</translation>
    </message>
    <message>
        <source>Poisson solve (DCT)</source>
        <translation>Poisson-Lösung (DCT)</translation>
    </message>
    <message>
        <source>bilateral re-weighting</source>
        <translation>bilaterale Neugewichtung</translation>
    </message>
    <message>
        <source>masked solve</source>
        <translation>Lösung mit Maske</translation>
    </message>
    <message>
        <source>done</source>
        <translation>fertig</translation>
    </message>
    <message>
        <source>cancelled; the session is valid</source>
        <translation>abgebrochen; die Sitzung ist gültig</translation>
    </message>
    <message>
        <source>operation cancelled</source>
        <translation>Vorgang abgebrochen</translation>
    </message>
    <message>
        <source>last entry incomplete (interrupted write); ignored</source>
        <translation>letzter Eintrag unvollständig (unterbrochenes Schreiben); übergangen</translation>
    </message>
    <message>
        <source>missing: the record of the frames and HDR images written is lost, so none can be checked</source>
        <translation>fehlt: die Aufzeichnung der geschriebenen Aufnahmen und HDR-Bilder ist verloren, daher kann keines geprüft werden</translation>
    </message>
    <message>
        <source>the journal records this frame but the file is missing</source>
        <translation>das Journal verzeichnet diese Aufnahme, aber die Datei fehlt</translation>
    </message>
    <message>
        <source>the journal records this HDR image but the file is missing</source>
        <translation>das Journal verzeichnet dieses HDR-Bild, aber die Datei fehlt</translation>
    </message>
    <message>
        <source>temporary file left by an interrupted write (safe to delete)</source>
        <translation>temporäre Datei eines unterbrochenen Schreibvorgangs (kann gelöscht werden)</translation>
    </message>
    <message>
        <source>file not found</source>
        <translation>Datei nicht gefunden</translation>
    </message>
    <message>
        <source>image is %1 x %2 but the camera is %3 x %4</source>
        <translation>das Bild ist %1 x %2, die Kamera aber %3 x %4</translation>
    </message>
</context>
<context>
    <name>md::exporting::OptionDecl</name>
    <message>
        <source>Format</source>
        <translation>Format</translation>
    </message>
    <message>
        <source>Map</source>
        <translation>Karte</translation>
    </message>
    <message>
        <source>Basis</source>
        <translation>Basis</translation>
    </message>
    <message>
        <source>Decimation</source>
        <translation>Ausdünnung</translation>
    </message>
    <message>
        <source>Vertical exaggeration</source>
        <translation>Vertikale Überhöhung</translation>
    </message>
    <message>
        <source>Image</source>
        <translation>Bild</translation>
    </message>
    <message>
        <source>Tile size</source>
        <translation>Kachelgröße</translation>
    </message>
    <message>
        <source>Tile overlap</source>
        <translation>Kachelüberlappung</translation>
    </message>
    <message>
        <source>Tile format</source>
        <translation>Kachelformat</translation>
    </message>
    <message>
        <source>Light azimuth (deg)</source>
        <translation>Lichtazimut (Grad)</translation>
    </message>
    <message>
        <source>Light elevation (deg)</source>
        <translation>Lichthöhe (Grad)</translation>
    </message>
    <message>
        <source>PTM lights</source>
        <translation>PTM-Lichter</translation>
    </message>
</context>
<context>
    <name>md::studio</name>
    <message>
        <source>ball</source>
        <translation>Kugel</translation>
    </message>
    <message>
        <source>edge</source>
        <translation>Kante</translation>
    </message>
    <message>
        <source>edge %1°</source>
        <translation>Kante %1°</translation>
    </message>
    <message>
        <source>LED positions, seen from above</source>
        <translation>LED-Positionen, von oben gesehen</translation>
    </message>
    <message>
        <source>x (mm)</source>
        <translation>x (mm)</translation>
    </message>
    <message>
        <source>y (mm)</source>
        <translation>y (mm)</translation>
    </message>
    <message>
        <source>nominal</source>
        <translation>nominell</translation>
    </message>
    <message>
        <source>measured</source>
        <translation>gemessen</translation>
    </message>
    <message>
        <source>LED intensity (relative)</source>
        <translation>LED-Intensität (relativ)</translation>
    </message>
    <message>
        <source>LED</source>
        <translation>LED</translation>
    </message>
    <message>
        <source>intensity</source>
        <translation>Intensität</translation>
    </message>
    <message>
        <source>R</source>
        <translation>R</translation>
    </message>
    <message>
        <source>G</source>
        <translation>G</translation>
    </message>
    <message>
        <source>B</source>
        <translation>B</translation>
    </message>
    <message>
        <source>ΔE00 per patch</source>
        <translation>ΔE00 je Farbfeld</translation>
    </message>
    <message>
        <source>patch</source>
        <translation>Farbfeld</translation>
    </message>
    <message>
        <source>ΔE00</source>
        <translation>ΔE00</translation>
    </message>
    <message>
        <source>target 2</source>
        <translation>Ziel 2</translation>
    </message>
    <message>
        <source>MTF per channel</source>
        <translation>MTF je Kanal</translation>
    </message>
    <message>
        <source>frequency (cycles/pixel)</source>
        <translation>Frequenz (Perioden/Pixel)</translation>
    </message>
    <message>
        <source>MTF</source>
        <translation>MTF</translation>
    </message>
    <message>
        <source>MTF50</source>
        <translation>MTF50</translation>
    </message>
    <message>
        <source>Stray light against the LED&apos;s zenith angle</source>
        <translation>Streulicht über dem Zenitwinkel der LED</translation>
    </message>
    <message>
        <source>zenith angle (deg)</source>
        <translation>Zenitwinkel (Grad)</translation>
    </message>
    <message>
        <source>scattered / direct</source>
        <translation>gestreut / direkt</translation>
    </message>
    <message>
        <source>model</source>
        <translation>Modell</translation>
    </message>
    <message>
        <source>LEDs located</source>
        <translation>Lokalisierte LEDs</translation>
    </message>
    <message>
        <source>mean shift from nominal</source>
        <translation>mittlere Abweichung vom Sollwert</translation>
    </message>
    <message>
        <source>tilt from the camera axis</source>
        <translation>Neigung gegen die Kameraachse</translation>
    </message>
    <message>
        <source>LEDs measured</source>
        <translation>Gemessene LEDs</translation>
    </message>
    <message>
        <source>intensity spread</source>
        <translation>Intensitätsstreuung</translation>
    </message>
    <message>
        <source>matrix diagonal</source>
        <translation>Matrixdiagonale</translation>
    </message>
    <message>
        <source>space</source>
        <translation>Farbraum</translation>
    </message>
    <message>
        <source>PSF sigma %1</source>
        <translation>PSF-Sigma %1</translation>
    </message>
</context>
<context>
    <name>md::studio::CalibrationOverlay</name>
    <message>
        <source>No capture yet</source>
        <translation>Noch keine Aufnahme</translation>
    </message>
</context>
<context>
    <name>md::studio::CalibrationPartPage</name>
    <message>
        <source>Target: %1. Calibration folder: %2</source>
        <translation>Kalibrierobjekt: %1. Kalibrierordner: %2</translation>
    </message>
    <message>
        <source>(%1)</source>
        <translation>(%1)</translation>
    </message>
    <message>
        <source>&amp;Capture</source>
        <translation>&amp;Aufnehmen</translation>
    </message>
    <message>
        <source>&amp;Redo</source>
        <translation>&amp;Wiederholen</translation>
    </message>
    <message>
        <source>&amp;Accept</source>
        <translation>Ü&amp;bernehmen</translation>
    </message>
    <message>
        <source>Use the %1 capture</source>
        <translation>Die Aufnahme aus „%1“ verwenden</translation>
    </message>
    <message>
        <source>Skip this part</source>
        <translation>Diesen Teil überspringen</translation>
    </message>
    <message>
        <source>Live view</source>
        <translation>Live-Ansicht</translation>
    </message>
    <message>
        <source>The live view is not part of this build.</source>
        <translation>Die Live-Ansicht ist in diesem Build nicht enthalten.</translation>
    </message>
    <message>
        <source>Result</source>
        <translation>Ergebnis</translation>
    </message>
    <message>
        <source>Could not accept: %1</source>
        <translation>Konnte nicht übernommen werden: %1</translation>
    </message>
    <message>
        <source>Accepted: the %1 section is in the calibration.</source>
        <translation>Übernommen: Der Abschnitt %1 ist in der Kalibrierung.</translation>
    </message>
    <message>
        <source>Capture again when the target is in place.</source>
        <translation>Erneut aufnehmen, sobald das Kalibrierobjekt liegt.</translation>
    </message>
    <message>
        <source>Capturing...</source>
        <translation>Aufnahme läuft...</translation>
    </message>
    <message>
        <source>Calibrating %1...</source>
        <translation>%1 wird kalibriert...</translation>
    </message>
    <message>
        <source>%1: %2</source>
        <translation>%1: %2</translation>
    </message>
    <message>
        <source>detection</source>
        <translation>Erkennung</translation>
    </message>
    <message>
        <source>all-on image</source>
        <translation>Bild mit allen LEDs an</translation>
    </message>
    <message>
        <source>warning: %1</source>
        <translation>Warnung: %1</translation>
    </message>
    <message>
        <source>Done. Accept the result, or Redo the capture.</source>
        <translation>Fertig. Das Ergebnis übernehmen oder die Aufnahme wiederholen.</translation>
    </message>
    <message>
        <source>Failed: %1</source>
        <translation>Fehlgeschlagen: %1</translation>
    </message>
    <message>
        <source>&amp;Calibrate</source>
        <translation>&amp;Kalibrieren</translation>
    </message>
</context>
<context>
    <name>md::studio::CalibrationSummaryPage</name>
    <message>
        <source>Summary</source>
        <translation>Zusammenfassung</translation>
    </message>
    <message>
        <source>Section</source>
        <translation>Abschnitt</translation>
    </message>
    <message>
        <source>Figure</source>
        <translation>Kennwert</translation>
    </message>
    <message>
        <source>Previous</source>
        <translation>Vorherige</translation>
    </message>
    <message>
        <source>This calibration</source>
        <translation>Diese Kalibrierung</translation>
    </message>
    <message>
        <source>Apply to the open session</source>
        <translation>Auf die geöffnete Sitzung anwenden</translation>
    </message>
    <message>
        <source>Reference it from the rig file</source>
        <translation>In der Aufbaudatei darauf verweisen</translation>
    </message>
    <message>
        <source>Applied to the open session.</source>
        <translation>Auf die geöffnete Sitzung angewendet.</translation>
    </message>
    <message>
        <source>The rig file %1 references this calibration.</source>
        <translation>Die Aufbaudatei %1 verweist auf diese Kalibrierung.</translation>
    </message>
    <message>
        <source>The previous calibration could not be read: %1</source>
        <translation>Die vorherige Kalibrierung konnte nicht gelesen werden: %1</translation>
    </message>
    <message>
        <source>Calibration: %1 (revision %2).</source>
        <translation>Kalibrierung: %1 (Revision %2).</translation>
    </message>
    <message>
        <source>Compared with %1 (revision %2).</source>
        <translation>Verglichen mit %1 (Revision %2).</translation>
    </message>
    <message>
        <source>There is no previous calibration to compare with.</source>
        <translation>Es gibt keine vorherige Kalibrierung zum Vergleich.</translation>
    </message>
    <message>
        <source>Accepted: %1.</source>
        <translation>Übernommen: %1.</translation>
    </message>
    <message>
        <source>Not calibrated in this run: %1.</source>
        <translation>In diesem Durchlauf nicht kalibriert: %1.</translation>
    </message>
</context>
<context>
    <name>md::studio::CalibrationWizard</name>
    <message>
        <source>Calibrate the rig</source>
        <translation>Aufbau kalibrieren</translation>
    </message>
    <message>
        <source>Capturing %1 (%2 of %3)</source>
        <translation>Aufnahme von %1 (%2 von %3)</translation>
    </message>
    <message>
        <source>The simulated rig places the %1 on the stage for you...</source>
        <translation>Der simulierte Aufbau legt %1 auf den Tisch...</translation>
    </message>
    <message>
        <source>The simulated rig has placed the %1 on the stage.</source>
        <translation>Der simulierte Aufbau hat %1 auf den Tisch gelegt.</translation>
    </message>
    <message>
        <source>The simulated rig could not place the %1: %2</source>
        <translation>Der simulierte Aufbau konnte %1 nicht auflegen: %2</translation>
    </message>
    <message>
        <source>Another part is running.</source>
        <translation>Ein anderer Teil läuft gerade.</translation>
    </message>
    <message>
        <source>Unknown part %1.</source>
        <translation>Unbekannter Teil %1.</translation>
    </message>
    <message>
        <source>The capture could not start.</source>
        <translation>Die Aufnahme konnte nicht starten.</translation>
    </message>
    <message>
        <source>The capture was cancelled.</source>
        <translation>Die Aufnahme wurde abgebrochen.</translation>
    </message>
    <message>
        <source>The capture failed: %1</source>
        <translation>Die Aufnahme ist fehlgeschlagen: %1</translation>
    </message>
    <message>
        <source>There is no result to accept.</source>
        <translation>Es gibt kein Ergebnis zum Übernehmen.</translation>
    </message>
    <message>
        <source>No session is open.</source>
        <translation>Es ist keine Sitzung geöffnet.</translation>
    </message>
    <message>
        <source>The open session is read-only.</source>
        <translation>Die geöffnete Sitzung ist schreibgeschützt.</translation>
    </message>
</context>
<context>
    <name>md::studio::CapturePanel</name>
    <message>
        <source>New Capture Session Folder</source>
        <translation>Neuer Sitzungsordner für die Aufnahme</translation>
    </message>
    <message>
        <source>Rig File</source>
        <translation>Aufbaudatei</translation>
    </message>
    <message>
        <source>Rig files (*.json)</source>
        <translation>Aufbaudateien (*.json)</translation>
    </message>
    <message>
        <source>Capture Plan</source>
        <translation>Aufnahmeplan</translation>
    </message>
    <message>
        <source>Capture plans (*.json)</source>
        <translation>Aufnahmepläne (*.json)</translation>
    </message>
    <message>
        <source>The plan cannot be read: %1</source>
        <translation>Der Plan kann nicht gelesen werden: %1</translation>
    </message>
    <message numerus="yes">
        <source>%n condition(s), about %1 at real timing</source>
        <translation>
            <numerusform>%n Beleuchtung, etwa %1 bei realen Zeiten</numerusform>
            <numerusform>%n Beleuchtungen, etwa %1 bei realen Zeiten</numerusform>
        </translation>
    </message>
    <message>
        <source>A capture is already running.</source>
        <translation>Es läuft bereits eine Aufnahme.</translation>
    </message>
    <message>
        <source>Choose an output folder for the new session.</source>
        <translation>Einen Ausgabeordner für die neue Sitzung wählen.</translation>
    </message>
    <message>
        <source>%1 already exists; a capture writes a new folder.</source>
        <translation>%1 existiert bereits; eine Aufnahme schreibt einen neuen Ordner.</translation>
    </message>
    <message>
        <source>Starting the capture...</source>
        <translation>Die Aufnahme wird gestartet...</translation>
    </message>
    <message>
        <source>starting</source>
        <translation>beginnt</translation>
    </message>
    <message>
        <source>The capture could not start.</source>
        <translation>Die Aufnahme konnte nicht starten.</translation>
    </message>
    <message>
        <source>Cancelling at the next frame...</source>
        <translation>Abbruch beim nächsten Bild...</translation>
    </message>
    <message>
        <source>pending</source>
        <translation>ausstehend</translation>
    </message>
    <message>
        <source>metering</source>
        <translation>misst Belichtung</translation>
    </message>
    <message>
        <source>capturing</source>
        <translation>nimmt auf</translation>
    </message>
    <message>
        <source>merging</source>
        <translation>führt zusammen</translation>
    </message>
    <message>
        <source>done</source>
        <translation>fertig</translation>
    </message>
    <message>
        <source>failed</source>
        <translation>fehlgeschlagen</translation>
    </message>
    <message numerus="yes">
        <source>Capturing %n condition(s) into %1</source>
        <translation>
            <numerusform>%n Beleuchtung wird in %1 aufgenommen</numerusform>
            <numerusform>%n Beleuchtungen werden in %1 aufgenommen</numerusform>
        </translation>
    </message>
    <message>
        <source>%1 of %2 conditions</source>
        <translation>%1 von %2 Beleuchtungen</translation>
    </message>
    <message>
        <source>ETA %1</source>
        <translation>noch etwa %1</translation>
    </message>
    <message>
        <source>paused</source>
        <translation>pausiert</translation>
    </message>
    <message>
        <source>%1, %2 µs</source>
        <translation>%1, %2 µs</translation>
    </message>
    <message>
        <source>Paused.</source>
        <translation>Pausiert.</translation>
    </message>
    <message>
        <source>Paused: %1</source>
        <translation>Pausiert: %1</translation>
    </message>
    <message>
        <source>Resumed.</source>
        <translation>Fortgesetzt.</translation>
    </message>
    <message>
        <source>Capture done: %1</source>
        <translation>Aufnahme fertig: %1</translation>
    </message>
    <message>
        <source>cancelled</source>
        <translation>abgebrochen</translation>
    </message>
    <message>
        <source>Capture cancelled; it can be resumed.</source>
        <translation>Aufnahme abgebrochen; sie kann fortgesetzt werden.</translation>
    </message>
    <message>
        <source>Capture failed: %1</source>
        <translation>Aufnahme fehlgeschlagen: %1</translation>
    </message>
    <message>
        <source>Setup</source>
        <translation>Einrichtung</translation>
    </message>
    <message>
        <source>Capture options</source>
        <translation>Aufnahmeoptionen</translation>
    </message>
    <message>
        <source>Rig:</source>
        <translation>Aufbau:</translation>
    </message>
    <message>
        <source>Simulated rig (default)</source>
        <translation>Simulierter Aufbau (Standard)</translation>
    </message>
    <message>
        <source>Rig file…</source>
        <translation>Aufbaudatei…</translation>
    </message>
    <message>
        <source>Plan:</source>
        <translation>Plan:</translation>
    </message>
    <message>
        <source>Standard</source>
        <translation>Standard</translation>
    </message>
    <message>
        <source>Plan file…</source>
        <translation>Plandatei…</translation>
    </message>
    <message>
        <source>Output folder:</source>
        <translation>Ausgabeordner:</translation>
    </message>
    <message>
        <source>a new session folder</source>
        <translation>ein neuer Sitzungsordner</translation>
    </message>
    <message>
        <source>Choose the new session folder</source>
        <translation>Den neuen Sitzungsordner wählen</translation>
    </message>
    <message>
        <source>Sample name:</source>
        <translation>Name der Probe:</translation>
    </message>
    <message>
        <source>Description:</source>
        <translation>Beschreibung:</translation>
    </message>
    <message>
        <source>Time scale:</source>
        <translation>Zeitfaktor:</translation>
    </message>
    <message>
        <source>Simulated rig only: every device wait times this factor (1 = real timing, 0 = none)</source>
        <translation>Nur simulierter Aufbau: jede Wartezeit der Geräte mal diesem Faktor (1 = reale Zeiten, 0 = keine)</translation>
    </message>
    <message>
        <source>Start</source>
        <translation>Starten</translation>
    </message>
    <message>
        <source>Pause</source>
        <translation>Pausieren</translation>
    </message>
    <message>
        <source>Resume</source>
        <translation>Fortsetzen</translation>
    </message>
    <message>
        <source>Cancel</source>
        <translation>Abbrechen</translation>
    </message>
    <message>
        <source>Resume capture</source>
        <translation>Aufnahme fortsetzen</translation>
    </message>
    <message>
        <source>Continue the open session&apos;s interrupted capture from its journal</source>
        <translation>Die unterbrochene Aufnahme der geöffneten Sitzung anhand ihres Journals fortsetzen</translation>
    </message>
    <message>
        <source>#</source>
        <translation>#</translation>
    </message>
    <message>
        <source>Condition</source>
        <translation>Beleuchtung</translation>
    </message>
    <message>
        <source>Status</source>
        <translation>Status</translation>
    </message>
    <message>
        <source>The last captured frame</source>
        <translation>Das zuletzt aufgenommene Bild</translation>
    </message>
</context>
<context>
    <name>md::studio::DeviceHost</name>
    <message>
        <source>the dome is not connected</source>
        <translation>die Kuppel ist nicht verbunden</translation>
    </message>
    <message>
        <source>autofocus is running; cancel it first</source>
        <translation>der Autofokus läuft; zuerst abbrechen</translation>
    </message>
    <message>
        <source>the stage is not connected</source>
        <translation>der Tisch ist nicht verbunden</translation>
    </message>
    <message>
        <source>the stage is still moving; stop it first</source>
        <translation>der Tisch fährt noch; zuerst anhalten</translation>
    </message>
    <message>
        <source>this stage has no speed setting</source>
        <translation>dieser Tisch hat keine Geschwindigkeitseinstellung</translation>
    </message>
    <message>
        <source>the camera is not connected</source>
        <translation>die Kamera ist nicht verbunden</translation>
    </message>
    <message>
        <source>autofocus needs the camera connected</source>
        <translation>der Autofokus braucht eine verbundene Kamera</translation>
    </message>
    <message>
        <source>autofocus needs the stage connected</source>
        <translation>der Autofokus braucht einen verbundenen Tisch</translation>
    </message>
    <message>
        <source>the stage is still moving</source>
        <translation>der Tisch fährt noch</translation>
    </message>
</context>
<context>
    <name>md::studio::DevicePanel</name>
    <message>
        <source>in use by the capture</source>
        <translation>von der Aufnahme belegt</translation>
    </message>
    <message>
        <source>Rig: %1</source>
        <translation>Aufbau: %1</translation>
    </message>
    <message>
        <source>simulated (default)</source>
        <translation>simuliert (Standard)</translation>
    </message>
    <message>
        <source>Reconnect</source>
        <translation>Neu verbinden</translation>
    </message>
    <message>
        <source>disconnected</source>
        <translation>getrennt</translation>
    </message>
    <message>
        <source>idle</source>
        <translation>bereit</translation>
    </message>
    <message>
        <source>busy</source>
        <translation>beschäftigt</translation>
    </message>
    <message>
        <source>error</source>
        <translation>Fehler</translation>
    </message>
    <message>
        <source>All on</source>
        <translation>Alle an</translation>
    </message>
    <message>
        <source>All off</source>
        <translation>Alle aus</translation>
    </message>
    <message>
        <source>Click an LED in the Dome view to light it alone.</source>
        <translation>Eine LED in der Kuppelansicht anklicken, um nur sie leuchten zu lassen.</translation>
    </message>
</context>
<context>
    <name>md::studio::ExportDialog</name>
    <message>
        <source>Export</source>
        <translation>Exportieren</translation>
    </message>
    <message>
        <source>Browse…</source>
        <translation>Durchsuchen…</translation>
    </message>
    <message>
        <source>Save to</source>
        <translation>Speichern unter</translation>
    </message>
    <message>
        <source>Cancel export</source>
        <translation>Export abbrechen</translation>
    </message>
    <message>
        <source>Report folder</source>
        <translation>Berichtsordner</translation>
    </message>
    <message>
        <source>Export to</source>
        <translation>Exportieren nach</translation>
    </message>
    <message>
        <source>Choose where to save the export.</source>
        <translation>Wählen Sie, wo der Export gespeichert wird.</translation>
    </message>
    <message>
        <source>Exporting…</source>
        <translation>Exportiere…</translation>
    </message>
    <message>
        <source>An export is running: cancel it first.</source>
        <translation>Ein Export läuft: brechen Sie ihn zuerst ab.</translation>
    </message>
    <message>
        <source>Export cancelled.</source>
        <translation>Export abgebrochen.</translation>
    </message>
    <message>
        <source>Wrote %1</source>
        <translation>%1 geschrieben</translation>
    </message>
</context>
<context>
    <name>md::studio::FocusStackDialog</name>
    <message>
        <source>Open Focus Stack</source>
        <translation>Fokusstapel öffnen</translation>
    </message>
    <message>
        <source>A fusion is running; cancel it first.</source>
        <translation>Eine Fusion läuft; zuerst abbrechen.</translation>
    </message>
    <message>
        <source>Cannot open the focus stack: %1</source>
        <translation>Der Fokusstapel kann nicht geöffnet werden: %1</translation>
    </message>
    <message numerus="yes">
        <source>%1 (%n slice(s))</source>
        <translation>
            <numerusform>%1 (%n Ebene)</numerusform>
            <numerusform>%1 (%n Ebenen)</numerusform>
        </translation>
    </message>
    <message>
        <source>Fusing…</source>
        <translation>Wird fusioniert…</translation>
    </message>
    <message>
        <source>Fusion cancelled.</source>
        <translation>Fusion abgebrochen.</translation>
    </message>
    <message>
        <source>Fusion failed: %1</source>
        <translation>Fusion fehlgeschlagen: %1</translation>
    </message>
    <message>
        <source>Fused</source>
        <translation>Fusioniert</translation>
    </message>
    <message>
        <source>Depth</source>
        <translation>Tiefe</translation>
    </message>
    <message>
        <source>Depth (stage Z where each pixel is sharpest): %1 (dark) to %2 (bright)</source>
        <translation>Tiefe (Tisch-Z, bei dem jedes Pixel am schärfsten ist): %1 (dunkel) bis %2 (hell)</translation>
    </message>
    <message numerus="yes">
        <source>All in focus: %1 × %2 px from %n slice(s)</source>
        <translation>
            <numerusform>Durchgehend scharf: %1 × %2 px aus %n Ebene</numerusform>
            <numerusform>Durchgehend scharf: %1 × %2 px aus %n Ebenen</numerusform>
        </translation>
    </message>
    <message>
        <source>Fused in %1 s (read %2, align %3, fuse %4 s).</source>
        <translation>Fusioniert in %1 s (Lesen %2, Ausrichten %3, Fusion %4 s).</translation>
    </message>
    <message>
        <source>Against the simulated truth: %1 dB PSNR</source>
        <translation>Gegen die simulierte Referenz: %1 dB PSNR</translation>
    </message>
    <message>
        <source>, depth RMSE %1.</source>
        <translation>, Tiefen-RMSE %1.</translation>
    </message>
    <message>
        <source>Click a pixel for its focus curve.</source>
        <translation>Ein Pixel anklicken für seine Fokuskurve.</translation>
    </message>
    <message>
        <source>fused depth</source>
        <translation>fusionierte Tiefe</translation>
    </message>
    <message>
        <source>Z (µm)</source>
        <translation>Z (µm)</translation>
    </message>
    <message>
        <source>focus measure / its peak</source>
        <translation>Fokusmaß / sein Maximum</translation>
    </message>
    <message>
        <source>Pixel (%1, %2): sharpest at %3, confidence %4 (measures over %5 × %5 px)</source>
        <translation>Pixel (%1, %2): am schärfsten bei %3, Konfidenz %4 (Maße über %5 × %5 px)</translation>
    </message>
    <message>
        <source>Focus Stack</source>
        <translation>Fokusstapel</translation>
    </message>
    <message>
        <source>Open Stack…</source>
        <translation>Stapel öffnen…</translation>
    </message>
    <message>
        <source>A folder with stack.json (microdome focus stack, or a tall-sample capture&apos;s focus/stack)</source>
        <translation>Ein Ordner mit stack.json (microdome focus stack oder focus/stack aus der Aufnahme einer hohen Probe)</translation>
    </message>
    <message>
        <source>Fuse</source>
        <translation>Fusionieren</translation>
    </message>
    <message>
        <source>Cancel</source>
        <translation>Abbrechen</translation>
    </message>
    <message>
        <source>Align slices</source>
        <translation>Ebenen ausrichten</translation>
    </message>
    <message>
        <source>Fit a magnification and shift between neighbouring slices (off: the slices as they are)</source>
        <translation>Vergrößerung und Verschiebung zwischen benachbarten Ebenen fitten (aus: die Ebenen unverändert)</translation>
    </message>
    <message>
        <source>No stack open.</source>
        <translation>Kein Stapel geöffnet.</translation>
    </message>
    <message>
        <source>All in focus</source>
        <translation>Durchgehend scharf</translation>
    </message>
    <message>
        <source>Click a pixel of either image for its focus curve.</source>
        <translation>Ein Pixel in einem der beiden Bilder anklicken für seine Fokuskurve.</translation>
    </message>
</context>
<context>
    <name>md::studio::MainWindow</name>
    <message numerus="yes">
        <source>The session has %n problem(s); see the Session panel.</source>
        <translation>
            <numerusform>Die Sitzung hat %n Problem; siehe das Sitzungsfenster.</numerusform>
            <numerusform>Die Sitzung hat %n Probleme; siehe das Sitzungsfenster.</numerusform>
        </translation>
    </message>
    <message>
        <source>&amp;File</source>
        <translation>&amp;Datei</translation>
    </message>
    <message>
        <source>&amp;Edit</source>
        <translation>&amp;Bearbeiten</translation>
    </message>
    <message>
        <source>&amp;View</source>
        <translation>&amp;Ansicht</translation>
    </message>
    <message>
        <source>&amp;Help</source>
        <translation>&amp;Hilfe</translation>
    </message>
    <message>
        <source>Open &amp;Recent</source>
        <translation>&amp;Zuletzt geöffnet</translation>
    </message>
    <message>
        <source>&amp;New Session...</source>
        <translation>&amp;Neue Sitzung...</translation>
    </message>
    <message>
        <source>Create a new session folder with the default dome</source>
        <translation>Einen neuen Sitzungsordner mit der Standardkuppel anlegen</translation>
    </message>
    <message>
        <source>&amp;Open Session...</source>
        <translation>Sitzung ö&amp;ffnen...</translation>
    </message>
    <message>
        <source>Open a session folder</source>
        <translation>Einen Sitzungsordner öffnen</translation>
    </message>
    <message>
        <source>&amp;Close Session</source>
        <translation>Sitzung &amp;schließen</translation>
    </message>
    <message>
        <source>Open &amp;Image...</source>
        <translation>&amp;Bild öffnen...</translation>
    </message>
    <message>
        <source>&amp;Quit</source>
        <translation>&amp;Beenden</translation>
    </message>
    <message>
        <source>Clear Recent Sessions</source>
        <translation>Liste der letzten Sitzungen leeren</translation>
    </message>
    <message>
        <source>&amp;Undo %1</source>
        <translation>&amp;Rückgängig: %1</translation>
    </message>
    <message>
        <source>&amp;Undo</source>
        <translation>&amp;Rückgängig</translation>
    </message>
    <message>
        <source>&amp;Redo %1</source>
        <translation>&amp;Wiederholen: %1</translation>
    </message>
    <message>
        <source>&amp;Redo</source>
        <translation>&amp;Wiederholen</translation>
    </message>
    <message>
        <source>Re&amp;name Sample...</source>
        <translation>Probe &amp;umbenennen...</translation>
    </message>
    <message>
        <source>Sample &amp;Description...</source>
        <translation>Proben&amp;beschreibung...</translation>
    </message>
    <message>
        <source>&amp;Reset Layout</source>
        <translation>Anordnung &amp;zurücksetzen</translation>
    </message>
    <message>
        <source>&amp;About MicroDome</source>
        <translation>&amp;Über MicroDome</translation>
    </message>
    <message>
        <source>About &amp;Qt</source>
        <translation>Über &amp;Qt</translation>
    </message>
    <message>
        <source>Session</source>
        <translation>Sitzung</translation>
    </message>
    <message>
        <source>Capture</source>
        <translation>Aufnahme</translation>
    </message>
    <message>
        <source>Dome</source>
        <translation>Kuppel</translation>
    </message>
    <message>
        <source>Image</source>
        <translation>Bild</translation>
    </message>
    <message>
        <source>Fit Inspector</source>
        <translation>Fit-Inspektor</translation>
    </message>
    <message>
        <source>Log</source>
        <translation>Protokoll</translation>
    </message>
    <message>
        <source>(none)</source>
        <translation>(keine)</translation>
    </message>
    <message>
        <source>Open Session</source>
        <translation>Sitzung öffnen</translation>
    </message>
    <message>
        <source>Could not open the session:
%1</source>
        <translation>Die Sitzung konnte nicht geöffnet werden:
%1</translation>
    </message>
    <message>
        <source>Could not open %1</source>
        <translation>%1 konnte nicht geöffnet werden</translation>
    </message>
    <message>
        <source>New Session</source>
        <translation>Neue Sitzung</translation>
    </message>
    <message>
        <source>Could not create the session:
%1</source>
        <translation>Die Sitzung konnte nicht angelegt werden:
%1</translation>
    </message>
    <message>
        <source>No HDR image for %1 yet.</source>
        <translation>Für %1 gibt es noch kein HDR-Bild.</translation>
    </message>
    <message>
        <source>MicroDome Studio</source>
        <translation>MicroDome Studio</translation>
    </message>
    <message>
        <source>%1 — MicroDome Studio</source>
        <translation>%1 — MicroDome Studio</translation>
    </message>
    <message>
        <source>No session open</source>
        <translation>Keine Sitzung geöffnet</translation>
    </message>
    <message>
        <source>Session: %1%2</source>
        <translation>Sitzung: %1%2</translation>
    </message>
    <message>
        <source> (read-only)</source>
        <translation> (schreibgeschützt)</translation>
    </message>
    <message numerus="yes">
        <source>%n warning(s)</source>
        <translation>
            <numerusform>%n Warnung</numerusform>
            <numerusform>%n Warnungen</numerusform>
        </translation>
    </message>
    <message numerus="yes">
        <source>%n error(s)</source>
        <translation>
            <numerusform>%n Fehler</numerusform>
            <numerusform>%n Fehler</numerusform>
        </translation>
    </message>
    <message>
        <source>&lt;h3&gt;MicroDome Studio&lt;/h3&gt;&lt;p&gt;Captures microscale reflectance (SVBRDF) and normals with a microscope camera, a hemispherical LED dome and a Z stage, after Nam et al., SIGGRAPH Asia 2016.&lt;/p&gt;&lt;p&gt;Built with:&lt;/p&gt;</source>
        <translation>&lt;h3&gt;MicroDome Studio&lt;/h3&gt;&lt;p&gt;Erfasst mikroskalige Reflektanz (SVBRDF) und Normalen mit einer Mikroskopkamera, einer halbkugelförmigen LED-Kuppel und einem Z-Tisch, nach Nam et al., SIGGRAPH Asia 2016.&lt;/p&gt;&lt;p&gt;Erstellt mit:&lt;/p&gt;</translation>
    </message>
    <message>
        <source>About MicroDome</source>
        <translation>Über MicroDome</translation>
    </message>
    <message>
        <source>New Session Folder</source>
        <translation>Neuer Sitzungsordner</translation>
    </message>
    <message>
        <source>Sample name:</source>
        <translation>Name der Probe:</translation>
    </message>
    <message>
        <source>Open Session Folder</source>
        <translation>Sitzungsordner öffnen</translation>
    </message>
    <message>
        <source>Open Image</source>
        <translation>Bild öffnen</translation>
    </message>
    <message>
        <source>Rename Sample</source>
        <translation>Probe umbenennen</translation>
    </message>
    <message>
        <source>Sample Description</source>
        <translation>Probenbeschreibung</translation>
    </message>
    <message>
        <source>Description:</source>
        <translation>Beschreibung:</translation>
    </message>
    <message>
        <source>%1: starting</source>
        <translation>%1: beginnt</translation>
    </message>
    <message>
        <source>%1: %2 %</source>
        <translation>%1: %2 %</translation>
    </message>
    <message>
        <source>%1 s left</source>
        <translation>noch %1 s</translation>
    </message>
    <message>
        <source>%1 min left</source>
        <translation>noch %1 min</translation>
    </message>
    <message>
        <source>&amp;Process</source>
        <translation>&amp;Verarbeiten</translation>
    </message>
    <message>
        <source>Compute &amp;Normals</source>
        <translation>&amp;Normalen berechnen</translation>
    </message>
    <message>
        <source>SH or photometric-stereo normals from the HDR images (microdome normals)</source>
        <translation>SH- oder Photometric-Stereo-Normalen aus den HDR-Bildern (microdome normals)</translation>
    </message>
    <message>
        <source>&amp;Fit SVBRDF...</source>
        <translation>SVBRDF &amp;fitten...</translation>
    </message>
    <message>
        <source>Basis BRDFs, weights and refined normals (microdome fit)</source>
        <translation>Basis-BRDFs, Gewichte und verfeinerte Normalen (microdome fit)</translation>
    </message>
    <message>
        <source>&amp;Resume Fit</source>
        <translation>Fit fo&amp;rtsetzen</translation>
    </message>
    <message>
        <source>Continue an interrupted fit from its last kept iteration (microdome fit --resume)</source>
        <translation>Einen unterbrochenen Fit ab seiner letzten behaltenen Iteration fortsetzen (microdome fit --resume)</translation>
    </message>
    <message>
        <source>Integrate &amp;Height</source>
        <translation>&amp;Höhe integrieren</translation>
    </message>
    <message>
        <source>Height in micrometres from the normals (microdome integrate)</source>
        <translation>Höhe in Mikrometern aus den Normalen (microdome integrate)</translation>
    </message>
    <message>
        <source>&amp;Cancel</source>
        <translation>&amp;Abbrechen</translation>
    </message>
    <message>
        <source>Stop the running step; the session stays valid</source>
        <translation>Den laufenden Schritt anhalten; die Sitzung bleibt gültig</translation>
    </message>
    <message>
        <source>Quit</source>
        <translation>Beenden</translation>
    </message>
    <message>
        <source>%1 is still running. Stop it and quit? The session stays valid.</source>
        <translation>%1 läuft noch. Anhalten und beenden? Die Sitzung bleibt gültig.</translation>
    </message>
    <message>
        <source>Normals</source>
        <translation>Normalen</translation>
    </message>
    <message>
        <source>Fit</source>
        <translation>Fit</translation>
    </message>
    <message>
        <source>Resumed fit</source>
        <translation>Fortgesetzter Fit</translation>
    </message>
    <message>
        <source>Height</source>
        <translation>Höhe</translation>
    </message>
    <message>
        <source>%1 done: %2</source>
        <translation>%1 fertig: %2</translation>
    </message>
    <message>
        <source>%1 cancelled; the session is valid.</source>
        <translation>%1 abgebrochen; die Sitzung ist gültig.</translation>
    </message>
    <message>
        <source>%1 failed: %2</source>
        <translation>%1 fehlgeschlagen: %2</translation>
    </message>
    <message>
        <source>&amp;Tools</source>
        <translation>&amp;Werkzeuge</translation>
    </message>
    <message>
        <source>&amp;Calibrate Rig...</source>
        <translation>Aufbau &amp;kalibrieren...</translation>
    </message>
    <message>
        <source>Light positions, stage normal, intensities, colour, resolution and stray light, part by part (the calibration wizard)</source>
        <translation>Lichtpositionen, Tischnormale, Intensitäten, Farbe, Auflösung und Streulicht, Teil für Teil (der Kalibrierassistent)</translation>
    </message>
    <message>
        <source>Open &amp;Focus Stack...</source>
        <translation>&amp;Fokusstapel öffnen...</translation>
    </message>
    <message>
        <source>Fuse a focus stack folder (stack.json): the all-in-focus image, the depth map and a pixel&apos;s focus curve</source>
        <translation>Einen Fokusstapel-Ordner (stack.json) fusionieren: das durchgehend scharfe Bild, die Tiefenkarte und die Fokuskurve eines Pixels</translation>
    </message>
    <message>
        <source>Devices</source>
        <translation>Geräte</translation>
    </message>
    <message>
        <source>Stage</source>
        <translation>Tisch</translation>
    </message>
    <message>
        <source>Resume Capture</source>
        <translation>Aufnahme fortsetzen</translation>
    </message>
    <message>
        <source>The capture of this session is incomplete. Resume it now on its rig?</source>
        <translation>Die Aufnahme dieser Sitzung ist unvollständig. Jetzt auf ihrem Aufbau fortsetzen?</translation>
    </message>
    <message>
        <source>Capture done: %1</source>
        <translation>Aufnahme fertig: %1</translation>
    </message>
    <message>
        <source>Capture cancelled; it can be resumed.</source>
        <translation>Aufnahme abgebrochen; sie kann fortgesetzt werden.</translation>
    </message>
    <message>
        <source>Capture failed: %1</source>
        <translation>Aufnahme fehlgeschlagen: %1</translation>
    </message>
    <message>
        <source>A capture is running. Stop it and quit? It can be resumed later.</source>
        <translation>Eine Aufnahme läuft. Anhalten und beenden? Sie kann später fortgesetzt werden.</translation>
    </message>
    <message>
        <source>Pixel (%1, %2) is inspected in the Fit Inspector tab.</source>
        <translation>Pixel (%1, %2) wird im Reiter „Fit-Inspektor“ untersucht.</translation>
    </message>
    <message>
        <source>Could not open the image:
%1</source>
        <translation>Das Bild konnte nicht geöffnet werden:
%1</translation>
    </message>
    <message>
        <source>Show an image (OpenEXR, PNG, TIFF, JPEG) in the Image panel</source>
        <translation>Ein Bild (OpenEXR, PNG, TIFF, JPEG) in der Bildansicht zeigen</translation>
    </message>
    <message>
        <source>%1 is running on %2.
Cancel it before opening %3, or keep it running? A cancelled step leaves its session valid (a fit can be resumed).</source>
        <translation>%1 läuft auf %2.
Vor dem Öffnen von %3 abbrechen oder weiterlaufen lassen? Ein abgebrochener Schritt hinterlässt eine gültige Sitzung (ein Fit kann fortgesetzt werden).</translation>
    </message>
    <message>
        <source>Cancel %1 and Open</source>
        <translation>%1 abbrechen und öffnen</translation>
    </message>
    <message>
        <source>Keep It Running and Open</source>
        <translation>Weiterlaufen lassen und öffnen</translation>
    </message>
    <message>
        <source>This session has no interrupted fit to resume; Process ▸ Fit SVBRDF... fits it again.</source>
        <translation>Diese Sitzung hat keinen unterbrochenen Fit zum Fortsetzen; Verarbeiten ▸ SVBRDF fitten... fittet sie neu.</translation>
    </message>
    <message>
        <source>%1 normals in %2 s</source>
        <translation>%1-Normalen in %2 s</translation>
    </message>
    <message numerus="yes">
        <source>K = %1, %n iteration(s); %2</source>
        <translation>
            <numerusform>K = %1, %n Iteration; %2</numerusform>
            <numerusform>K = %1, %n Iterationen; %2</numerusform>
        </translation>
    </message>
    <message>
        <source>results/height_um.exr written</source>
        <translation>results/height_um.exr geschrieben</translation>
    </message>
    <message>
        <source>Session in Use</source>
        <translation>Sitzung in Gebrauch</translation>
    </message>
    <message>
        <source>%1 did not start: %2
Wait until that step has finished (or stop it), then try again.</source>
        <translation>%1 wurde nicht gestartet: %2
Warten Sie, bis dieser Schritt fertig ist (oder halten Sie ihn an), und versuchen Sie es dann erneut.</translation>
    </message>
    <message>
        <source>Images (*.exr *.png *.tif *.tiff *.jpg *.jpeg);;OpenEXR images (*.exr);;All files (*)</source>
        <translation>Bilder (*.exr *.png *.tif *.tiff *.jpg *.jpeg);;OpenEXR-Bilder (*.exr);;Alle Dateien (*)</translation>
    </message>
    <message>
        <source>&amp;Export...</source>
        <translation>&amp;Exportieren...</translation>
    </message>
    <message>
        <source>Export maps, meshes, glTF, PTM, DeepZoom tiles or an HTML report of the session</source>
        <translation>Karten, Netze, glTF, PTM, DeepZoom-Kacheln oder einen HTML-Bericht der Sitzung exportieren</translation>
    </message>
    <message>
        <source>Height view</source>
        <translation>Höhenansicht</translation>
    </message>
    <message>
        <source>Basis BRDFs</source>
        <translation>Basis-BRDFs</translation>
    </message>
    <message>
        <source>Mosaic</source>
        <translation>Mosaik</translation>
    </message>
    <message>
        <source>A mosaic capture is running. Stop it and quit? The mosaic can be resumed later.</source>
        <translation>Eine Mosaikaufnahme läuft. Anhalten und beenden? Das Mosaik kann später fortgesetzt werden.</translation>
    </message>
</context>
<context>
    <name>md::studio::MosaicCaptureRunner</name>
    <message>
        <source>%1 tiles captured (%2 already complete), %3 frames in %4 s</source>
        <translation>%1 Kacheln aufgenommen (%2 schon vollständig), %3 Bilder in %4 s</translation>
    </message>
    <message>
        <source>cancelled; the mosaic can be resumed</source>
        <translation>abgebrochen; das Mosaik kann fortgesetzt werden</translation>
    </message>
</context>
<context>
    <name>md::studio::MosaicPanel</name>
    <message>
        <source>%1 s</source>
        <translation>%1 s</translation>
    </message>
    <message>
        <source>%1 min</source>
        <translation>%1 min</translation>
    </message>
    <message>
        <source>%1 h</source>
        <translation>%1 h</translation>
    </message>
    <message>
        <source>Overview Image</source>
        <translation>Übersichtsbild</translation>
    </message>
    <message>
        <source>Images (*.exr *.png *.tif *.tiff *.jpg *.jpeg)</source>
        <translation>Bilder (*.exr *.png *.tif *.tiff *.jpg *.jpeg)</translation>
    </message>
    <message>
        <source>New Mosaic Folder</source>
        <translation>Neuer Mosaik-Ordner</translation>
    </message>
    <message>
        <source>Open Mosaic</source>
        <translation>Mosaik öffnen</translation>
    </message>
    <message>
        <source>The rig file cannot be read: %1</source>
        <translation>Die Rig-Datei kann nicht gelesen werden: %1</translation>
    </message>
    <message>
        <source>Could not open the overview image: %1</source>
        <translation>Das Übersichtsbild konnte nicht geöffnet werden: %1</translation>
    </message>
    <message>
        <source>Overview %1 covers x %2 to %3 mm, y %4 to %5 mm.</source>
        <translation>Die Übersicht %1 deckt x %2 bis %3 mm, y %4 bis %5 mm ab.</translation>
    </message>
    <message>
        <source>Rectangle</source>
        <translation>Rechteck</translation>
    </message>
    <message numerus="yes">
        <source>Polygon of %n vertices</source>
        <translation>
            <numerusform>Polygon mit %n Ecke</numerusform>
            <numerusform>Polygon mit %n Ecken</numerusform>
        </translation>
    </message>
    <message>
        <source>%1: x %2 to %3 mm, y %4 to %5 mm</source>
        <translation>%1: x %2 bis %3 mm, y %4 bis %5 mm</translation>
    </message>
    <message>
        <source>Draw the region with the Rectangle or Polygon tool.</source>
        <translation>Den Bereich mit dem Werkzeug Rechteck oder Polygon zeichnen.</translation>
    </message>
    <message>
        <source>No plan: see the message above.</source>
        <translation>Kein Plan: siehe die Meldung oben.</translation>
    </message>
    <message numerus="yes">
        <source>%n tile(s) in %1 rows × %2 columns, %3 mm of travel (serpentine %4 mm), about %5 on this rig</source>
        <translation>
            <numerusform>%n Kachel in %1 Zeilen × %2 Spalten, %3 mm Fahrweg (Zickzack %4 mm), etwa %5 auf diesem Rig</numerusform>
            <numerusform>%n Kacheln in %1 Zeilen × %2 Spalten, %3 mm Fahrweg (Zickzack %4 mm), etwa %5 auf diesem Rig</numerusform>
        </translation>
    </message>
    <message>
        <source>Draw a region first.</source>
        <translation>Zuerst einen Bereich zeichnen.</translation>
    </message>
    <message>
        <source>The plan is not valid: %1</source>
        <translation>Der Plan ist ungültig: %1</translation>
    </message>
    <message>
        <source>Choose a folder for the new mosaic.</source>
        <translation>Einen Ordner für das neue Mosaik wählen.</translation>
    </message>
    <message>
        <source>Could not create the mosaic: %1</source>
        <translation>Das Mosaik konnte nicht angelegt werden: %1</translation>
    </message>
    <message>
        <source>Could not open the mosaic: %1</source>
        <translation>Das Mosaik konnte nicht geöffnet werden: %1</translation>
    </message>
    <message>
        <source>Mosaic %1</source>
        <translation>Mosaik %1</translation>
    </message>
    <message>
        <source>The mosaic is being captured; cancel the capture first.</source>
        <translation>Das Mosaik wird gerade aufgenommen; zuerst die Aufnahme abbrechen.</translation>
    </message>
    <message>
        <source>No mosaic is open: plan a new one below, or open a mosaic folder.</source>
        <translation>Kein Mosaik geöffnet: unten ein neues planen oder einen Mosaik-Ordner öffnen.</translation>
    </message>
    <message>
        <source>Could not read the mosaic: %1</source>
        <translation>Das Mosaik konnte nicht gelesen werden: %1</translation>
    </message>
    <message>
        <source>%1 is only planned: create the mosaic and capture it first.</source>
        <translation>%1 ist nur geplant: erst das Mosaik anlegen und aufnehmen.</translation>
    </message>
    <message>
        <source>%1 has no session yet.</source>
        <translation>%1 hat noch keine Sitzung.</translation>
    </message>
    <message>
        <source>The session of %1 is missing (%2): the journal says it was captured.</source>
        <translation>Die Sitzung von %1 fehlt (%2): laut Journal wurde sie aufgenommen.</translation>
    </message>
    <message>
        <source>No DeepZoom pyramid in %1</source>
        <translation>Keine DeepZoom-Pyramide in %1</translation>
    </message>
    <message>
        <source>DeepZoom: %1</source>
        <translation>DeepZoom: %1</translation>
    </message>
    <message>
        <source>The pyramid&apos;s tiles cannot be read.</source>
        <translation>Die Kacheln der Pyramide können nicht gelesen werden.</translation>
    </message>
    <message>
        <source>Open or create a mosaic first.</source>
        <translation>Zuerst ein Mosaik öffnen oder anlegen.</translation>
    </message>
    <message>
        <source>The mosaic is being captured already.</source>
        <translation>Das Mosaik wird bereits aufgenommen.</translation>
    </message>
    <message>
        <source>tile %1 of %2</source>
        <translation>Kachel %1 von %2</translation>
    </message>
    <message>
        <source>moving</source>
        <translation>Fahrt</translation>
    </message>
    <message>
        <source>focusing</source>
        <translation>Fokussierung</translation>
    </message>
    <message>
        <source>capturing</source>
        <translation>Aufnahme</translation>
    </message>
    <message>
        <source>ETA %1</source>
        <translation>noch %1</translation>
    </message>
    <message>
        <source>paused</source>
        <translation>angehalten</translation>
    </message>
    <message>
        <source>Paused.</source>
        <translation>Angehalten.</translation>
    </message>
    <message>
        <source>Paused: %1</source>
        <translation>Angehalten: %1</translation>
    </message>
    <message>
        <source>Resumed.</source>
        <translation>Fortgesetzt.</translation>
    </message>
    <message>
        <source>starting</source>
        <translation>Start</translation>
    </message>
    <message>
        <source>Starting the mosaic capture...</source>
        <translation>Die Mosaikaufnahme startet …</translation>
    </message>
    <message>
        <source>The mosaic capture could not start.</source>
        <translation>Die Mosaikaufnahme konnte nicht starten.</translation>
    </message>
    <message>
        <source>done</source>
        <translation>fertig</translation>
    </message>
    <message>
        <source>Mosaic captured: %1</source>
        <translation>Mosaik aufgenommen: %1</translation>
    </message>
    <message>
        <source>cancelled</source>
        <translation>abgebrochen</translation>
    </message>
    <message>
        <source>Mosaic capture cancelled; it can be resumed with Capture.</source>
        <translation>Mosaikaufnahme abgebrochen; Aufnehmen setzt sie fort.</translation>
    </message>
    <message>
        <source>failed</source>
        <translation>fehlgeschlagen</translation>
    </message>
    <message>
        <source>Mosaic capture failed: %1</source>
        <translation>Mosaikaufnahme fehlgeschlagen: %1</translation>
    </message>
    <message>
        <source>Cancelling at the next frame...</source>
        <translation>Wird beim nächsten Bild abgebrochen …</translation>
    </message>
    <message>
        <source>The mosaic capture is not part of this build (devices/mosaic).</source>
        <translation>Die Mosaikaufnahme ist in diesem Build nicht enthalten (devices/mosaic).</translation>
    </message>
    <message>
        <source>%1 × %2 px at %3 µm/px: a field of %4 × %5 mm</source>
        <translation>%1 × %2 px bei %3 µm/px: ein Bildfeld von %4 × %5 mm</translation>
    </message>
    <message>
        <source>The mosaic capture (devices/mosaic) is not part of this build; use `microdome mosaic capture`.</source>
        <translation>Die Mosaikaufnahme (devices/mosaic) ist in diesem Build nicht enthalten; `microdome mosaic capture` verwenden.</translation>
    </message>
    <message>
        <source>Mosaic</source>
        <translation>Mosaik</translation>
    </message>
    <message>
        <source>Open Mosaic...</source>
        <translation>Mosaik öffnen …</translation>
    </message>
    <message>
        <source>Open a mosaic folder (mosaic.json): its tiles coloured by their state</source>
        <translation>Einen Mosaik-Ordner (mosaic.json) öffnen: seine Kacheln nach ihrem Zustand gefärbt</translation>
    </message>
    <message>
        <source>New Plan</source>
        <translation>Neuer Plan</translation>
    </message>
    <message>
        <source>Close the mosaic and plan a new one from its settings</source>
        <translation>Das Mosaik schließen und mit seinen Einstellungen ein neues planen</translation>
    </message>
    <message>
        <source>Capture</source>
        <translation>Aufnehmen</translation>
    </message>
    <message>
        <source>Pause</source>
        <translation>Pause</translation>
    </message>
    <message>
        <source>Resume</source>
        <translation>Fortsetzen</translation>
    </message>
    <message>
        <source>Cancel</source>
        <translation>Abbrechen</translation>
    </message>
    <message>
        <source>Plan</source>
        <translation>Plan</translation>
    </message>
    <message>
        <source>Tile:</source>
        <translation>Kachel:</translation>
    </message>
    <message>
        <source>Stage travel:</source>
        <translation>Verfahrweg:</translation>
    </message>
    <message>
        <source>X from</source>
        <translation>X von</translation>
    </message>
    <message>
        <source>X to</source>
        <translation>X bis</translation>
    </message>
    <message>
        <source>Y from</source>
        <translation>Y von</translation>
    </message>
    <message>
        <source>Y to</source>
        <translation>Y bis</translation>
    </message>
    <message>
        <source>Region:</source>
        <translation>Bereich:</translation>
    </message>
    <message>
        <source>Select</source>
        <translation>Auswählen</translation>
    </message>
    <message>
        <source>Click a tile to select it, double-click to open its session; drag to pan, wheel to zoom</source>
        <translation>Klick wählt eine Kachel, Doppelklick öffnet ihre Sitzung; Ziehen verschiebt, das Mausrad zoomt</translation>
    </message>
    <message>
        <source>Drag a rectangle over the stage travel or the overview</source>
        <translation>Ein Rechteck über den Verfahrweg oder die Übersicht ziehen</translation>
    </message>
    <message>
        <source>Polygon</source>
        <translation>Polygon</translation>
    </message>
    <message>
        <source>Click each vertex; double-click, Enter or a click on the first vertex closes it</source>
        <translation>Jede Ecke anklicken; Doppelklick, Eingabe oder ein Klick auf die erste Ecke schließt das Polygon</translation>
    </message>
    <message>
        <source>Fit</source>
        <translation>Einpassen</translation>
    </message>
    <message>
        <source>Show the whole travel and plan</source>
        <translation>Den ganzen Verfahrweg und Plan zeigen</translation>
    </message>
    <message>
        <source>Overview...</source>
        <translation>Übersicht …</translation>
    </message>
    <message>
        <source>Show an image under the plan (fitted into the stage travel)</source>
        <translation>Ein Bild unter dem Plan zeigen (in den Verfahrweg eingepasst)</translation>
    </message>
    <message>
        <source>Overlap:</source>
        <translation>Überlappung:</translation>
    </message>
    <message>
        <source>The part of the field neighbouring tiles share, on each axis</source>
        <translation>Der Anteil des Bildfelds, den benachbarte Kacheln teilen, je Achse</translation>
    </message>
    <message>
        <source>Order:</source>
        <translation>Reihenfolge:</translation>
    </message>
    <message>
        <source>Serpentine rows</source>
        <translation>Zeilen im Zickzack</translation>
    </message>
    <message>
        <source>Shortest travel (2-opt)</source>
        <translation>Kürzester Weg (2-opt)</translation>
    </message>
    <message>
        <source>Focus:</source>
        <translation>Fokus:</translation>
    </message>
    <message>
        <source>Autofocus per tile</source>
        <translation>Autofokus je Kachel</translation>
    </message>
    <message>
        <source>Focus map</source>
        <translation>Fokuskarte</translation>
    </message>
    <message>
        <source>Fixed Z</source>
        <translation>Festes Z</translation>
    </message>
    <message>
        <source>Fixed: every tile&apos;s Z; autofocus: where each tile&apos;s search starts</source>
        <translation>Fest: das Z jeder Kachel; Autofokus: wo die Suche jeder Kachel beginnt</translation>
    </message>
    <message>
        <source>x,y,z; x,y,z; ... (mm, mm, µm)</source>
        <translation>x,y,z; x,y,z; … (mm, mm, µm)</translation>
    </message>
    <message>
        <source>The measured focus points the map is interpolated from</source>
        <translation>Die gemessenen Fokuspunkte, aus denen die Karte interpoliert wird</translation>
    </message>
    <message>
        <source>Folder:</source>
        <translation>Ordner:</translation>
    </message>
    <message>
        <source>a new mosaic folder</source>
        <translation>ein neuer Mosaik-Ordner</translation>
    </message>
    <message>
        <source>Choose the new mosaic folder</source>
        <translation>Den neuen Mosaik-Ordner wählen</translation>
    </message>
    <message>
        <source>Create</source>
        <translation>Anlegen</translation>
    </message>
    <message>
        <source>Write the plan into a new mosaic folder (mosaic.json)</source>
        <translation>Den Plan in einen neuen Mosaik-Ordner schreiben (mosaic.json)</translation>
    </message>
    <message>
        <source>Stitched result</source>
        <translation>Zusammengesetztes Ergebnis</translation>
    </message>
    <message>
        <source>Open in Height View</source>
        <translation>In der Höhenansicht öffnen</translation>
    </message>
    <message>
        <source>Open MOSAIC/stitched as the studio&apos;s session: its heights in the Height view</source>
        <translation>MOSAIC/stitched als Sitzung des Studios öffnen: seine Höhen in der Höhenansicht</translation>
    </message>
    <message>
        <source>Show under the Tiles</source>
        <translation>Unter den Kacheln zeigen</translation>
    </message>
    <message>
        <source>The stitched preview as the overview, at the canvas&apos;s place in mm</source>
        <translation>Die Vorschau des Ergebnisses als Übersicht, an der Stelle der Leinwand in mm</translation>
    </message>
    <message numerus="yes">
        <source>and %n more tile(s) with problems</source>
        <translation>
            <numerusform>und %n weitere Kachel mit Problemen</numerusform>
            <numerusform>und %n weitere Kacheln mit Problemen</numerusform>
        </translation>
    </message>
</context>
<context>
    <name>md::studio::StagePanel</name>
    <message>
        <source>Focus: %1</source>
        <translation>Fokus: %1</translation>
    </message>
    <message>
        <source>The devices are in use by the capture.</source>
        <translation>Die Geräte sind von der Aufnahme belegt.</translation>
    </message>
    <message>
        <source>Autofocus is already running.</source>
        <translation>Der Autofokus läuft bereits.</translation>
    </message>
    <message>
        <source>Autofocus needs the rig&apos;s camera and stage connected (Devices panel).</source>
        <translation>Der Autofokus braucht Kamera und Tisch des Aufbaus verbunden (Gerätefenster).</translation>
    </message>
    <message>
        <source>The stage is still moving.</source>
        <translation>Der Tisch fährt noch.</translation>
    </message>
    <message>
        <source>Stopped at %1.</source>
        <translation>Angehalten bei %1.</translation>
    </message>
    <message>
        <source>Error: %1</source>
        <translation>Fehler: %1</translation>
    </message>
    <message>
        <source>no Device panel</source>
        <translation>kein Gerätefenster</translation>
    </message>
    <message>
        <source>in use by the capture</source>
        <translation>von der Aufnahme belegt</translation>
    </message>
    <message>
        <source>not connected</source>
        <translation>nicht verbunden</translation>
    </message>
    <message>
        <source>the rig has no stage</source>
        <translation>der Aufbau hat keinen Tisch</translation>
    </message>
    <message>
        <source>autofocus</source>
        <translation>Autofokus</translation>
    </message>
    <message>
        <source>moving</source>
        <translation>fährt</translation>
    </message>
    <message>
        <source>disconnected</source>
        <translation>getrennt</translation>
    </message>
    <message>
        <source>idle</source>
        <translation>bereit</translation>
    </message>
    <message>
        <source>busy</source>
        <translation>beschäftigt</translation>
    </message>
    <message>
        <source>error</source>
        <translation>Fehler</translation>
    </message>
    <message>
        <source>Z = %1</source>
        <translation>Z = %1</translation>
    </message>
    <message>
        <source>Z = —</source>
        <translation>Z = —</translation>
    </message>
    <message>
        <source>Limits %1 … %2</source>
        <translation>Grenzen %1 … %2</translation>
    </message>
    <message>
        <source>Focus: not measured yet (a frame is grabbed and measured in the devices thread).</source>
        <translation>Fokus: noch nicht gemessen (ein Bild wird im Geräte-Thread aufgenommen und gemessen).</translation>
    </message>
    <message>
        <source>Focus (%1, whole frame): %2 at Z = %3</source>
        <translation>Fokus (%1, ganzes Bild): %2 bei Z = %3</translation>
    </message>
    <message>
        <source>Autofocus: frame %1 of at most %2, Z = %3</source>
        <translation>Autofokus: Bild %1 von höchstens %2, Z = %3</translation>
    </message>
    <message>
        <source>Autofocus searches ±%1 around Z with at most %2 frames and leaves the stage at the focus.</source>
        <translation>Der Autofokus sucht ±%1 um Z mit höchstens %2 Bildern und lässt den Tisch im Fokus stehen.</translation>
    </message>
    <message>
        <source>Best focus at Z = %1 after %2 frames (%3 s; depth of field %4); the stage is there.</source>
        <translation>Bester Fokus bei Z = %1 nach %2 Bildern (%3 s; Schärfentiefe %4); der Tisch steht dort.</translation>
    </message>
    <message>
        <source>Autofocus cancelled after %1 frames, at Z = %2.</source>
        <translation>Autofokus nach %1 Bildern abgebrochen, bei Z = %2.</translation>
    </message>
    <message>
        <source>Autofocus failed: %1</source>
        <translation>Autofokus fehlgeschlagen: %1</translation>
    </message>
    <message>
        <source>Position</source>
        <translation>Position</translation>
    </message>
    <message>
        <source>Move</source>
        <translation>Verfahren</translation>
    </message>
    <message>
        <source>Jog by %1</source>
        <translation>Um %1 verfahren</translation>
    </message>
    <message>
        <source>Go to</source>
        <translation>Anfahren</translation>
    </message>
    <message>
        <source>Go</source>
        <translation>Los</translation>
    </message>
    <message>
        <source>Home</source>
        <translation>Referenzfahrt</translation>
    </message>
    <message>
        <source>Stop</source>
        <translation>Stopp</translation>
    </message>
    <message>
        <source>Speed</source>
        <translation>Geschwindigkeit</translation>
    </message>
    <message>
        <source>Page Up / Page Down: ±1 µm; with Shift ±10 µm, with Ctrl ±100 µm.</source>
        <translation>Bild auf / Bild ab: ±1 µm; mit Umschalt ±10 µm, mit Strg ±100 µm.</translation>
    </message>
    <message>
        <source>Focus</source>
        <translation>Fokus</translation>
    </message>
    <message>
        <source>Measure</source>
        <translation>Messen</translation>
    </message>
    <message>
        <source>after each move</source>
        <translation>nach jeder Bewegung</translation>
    </message>
    <message>
        <source>Autofocus</source>
        <translation>Autofokus</translation>
    </message>
    <message>
        <source>Cancel</source>
        <translation>Abbrechen</translation>
    </message>
</context>
<context>
    <name>md::studio::StudioDocument</name>
    <message>
        <source>No session is open.</source>
        <translation>Es ist keine Sitzung geöffnet.</translation>
    </message>
    <message>
        <source>The session %1 is read-only; it cannot be edited.</source>
        <translation>Die Sitzung %1 ist schreibgeschützt und kann nicht bearbeitet werden.</translation>
    </message>
    <message>
        <source>Rename sample to &quot;%1&quot;</source>
        <translation>Probe in „%1“ umbenennen</translation>
    </message>
    <message>
        <source>Edit sample description</source>
        <translation>Probenbeschreibung bearbeiten</translation>
    </message>
    <message>
        <source>Set sample %1</source>
        <translation>Probenfeld %1 setzen</translation>
    </message>
</context>
<context>
    <name>md::svbrdf::FitOptionDecl</name>
    <message>
        <source>number of bases; auto: the smallest K whose 10-fold cross-validation error is within 3 % of the best, plus a basis for a small material</source>
        <translation>Anzahl der Basen; auto: das kleinste K, dessen 10-fache Kreuzvalidierungsfehler höchstens 3 % über dem besten liegt, plus eine Basis für ein kleines Material</translation>
    </message>
    <message>
        <source>Bases</source>
        <translation>Basen</translation>
    </message>
    <message>
        <source>Number of bases</source>
        <translation>Anzahl der Basen</translation>
    </message>
    <message>
        <source>largest K tried by --k auto</source>
        <translation>größtes von --k auto versuchtes K</translation>
    </message>
    <message>
        <source>Largest K tried</source>
        <translation>Größtes versuchtes K</translation>
    </message>
    <message>
        <source>--k auto also looks for materials too small to move the global CV error: the poorly explained pixels, if at least this share of the sample, get a basis when it halves their error (0 = off)</source>
        <translation>--k auto sucht auch Materialien, die zu klein sind, um den globalen CV-Fehler zu bewegen: die schlecht erklärten Pixel erhalten, wenn sie mindestens diesen Anteil der Stichprobe bilden, eine Basis, wenn diese ihren Fehler halbiert (0 = aus)</translation>
    </message>
    <message>
        <source>Small materials from</source>
        <translation>Kleine Materialien ab</translation>
    </message>
    <message>
        <source>alternating iterations at most (the fit stops earlier when the CV error rises)</source>
        <translation>höchstens so viele abwechselnde Iterationen (der Fit endet früher, wenn der CV-Fehler steigt)</translation>
    </message>
    <message>
        <source>Iterations at most</source>
        <translation>Höchstens Iterationen</translation>
    </message>
    <message>
        <source>lights left out of the whole fit, for the held-out error figures</source>
        <translation>Lichter, die aus dem ganzen Fit herausgehalten werden, für die Fehlerzahlen der zurückgehaltenen Lichter</translation>
    </message>
    <message>
        <source>Evaluation</source>
        <translation>Auswertung</translation>
    </message>
    <message>
        <source>Held-out lights</source>
        <translation>Zurückgehaltene Lichter</translation>
    </message>
    <message>
        <source>random seed: held-out lights, folds, pixel samples</source>
        <translation>Zufallsstartwert: zurückgehaltene Lichter, Faltungen, Pixelstichproben</translation>
    </message>
    <message>
        <source>Random seed</source>
        <translation>Zufallsstartwert</translation>
    </message>
    <message>
        <source>refine the normals per pixel</source>
        <translation>die Normalen pro Pixel verfeinern</translation>
    </message>
    <message>
        <source>Normals</source>
        <translation>Normalen</translation>
    </message>
    <message>
        <source>Refine the normals per pixel</source>
        <translation>Normalen pro Pixel verfeinern</translation>
    </message>
    <message>
        <source>moving a normal this many degrees from its measured start costs the pixel&apos;s whole starting misfit (0 = no prior)</source>
        <translation>eine Normale um so viele Grad von ihrem gemessenen Start zu bewegen kostet die ganze Anfangsabweichung des Pixels (0 = kein Prior)</translation>
    </message>
    <message>
        <source>Prior width</source>
        <translation>Priorbreite</translation>
    </message>
    <message>
        <source>with the SH and PS maps: a pixel&apos;s prior width is at least this factor times the angle between the two maps there (0: the same width everywhere)</source>
        <translation>mit SH- und PS-Karte: die Priorbreite eines Pixels ist mindestens dieser Faktor mal dem Winkel zwischen beiden Karten dort (0: überall dieselbe Breite)</translation>
    </message>
    <message>
        <source>Prior spread (two maps)</source>
        <translation>Priorweitung (zwei Karten)</translation>
    </message>
    <message>
        <source>with the PS map alone: a pixel&apos;s prior width is at least this many degrees times the PS fit&apos;s relative residual there (0: the same width)</source>
        <translation>nur mit der PS-Karte: die Priorbreite eines Pixels ist mindestens so viele Grad mal dem relativen Residuum des PS-Fits dort (0: dieselbe Breite)</translation>
    </message>
    <message>
        <source>Prior from the PS residual</source>
        <translation>Prior aus dem PS-Residuum</translation>
    </message>
    <message>
        <source>start from the per-pixel weighted mean of results/normals_sh.exr and normals_ps.exr when both exist (off: the SH normals alone)</source>
        <translation>vom pixelweise gewichteten Mittel aus results/normals_sh.exr und normals_ps.exr ausgehen, wenn beide vorhanden sind (aus: nur die SH-Normalen)</translation>
    </message>
    <message>
        <source>Start from the SH and PS normals</source>
        <translation>Von den SH- und PS-Normalen ausgehen</translation>
    </message>
    <message>
        <source>with both maps: a pixel&apos;s SH normal replaces the mean where it explains the data at least this fraction better (1 = never)</source>
        <translation>mit beiden Karten: die SH-Normale eines Pixels ersetzt das Mittel, wo sie die Daten um mindestens diesen Anteil besser erklärt (1 = nie)</translation>
    </message>
    <message>
        <source>SH choice margin</source>
        <translation>SH-Auswahlschwelle</translation>
    </message>
    <message>
        <source>with both maps: the PS normal&apos;s largest share of the mean, where its Lambertian residual is low (0 = SH alone)</source>
        <translation>mit beiden Karten: der größte Anteil der PS-Normale am Mittel, wo ihr Lambert-Residuum klein ist (0 = nur SH)</translation>
    </message>
    <message>
        <source>PS share at most</source>
        <translation>Höchstens PS-Anteil</translation>
    </message>
    <message>
        <source>an observation below this fraction of its prediction is taken for a shadow and left out (0 = no such test)</source>
        <translation>eine Beobachtung unter diesem Anteil ihrer Vorhersage gilt als Schatten und bleibt außen vor (0 = kein solcher Test)</translation>
    </message>
    <message>
        <source>Model</source>
        <translation>Modell</translation>
    </message>
    <message>
        <source>Shadow ratio</source>
        <translation>Schattenverhältnis</translation>
    </message>
    <message>
        <source>leave out the LEDs the relief of the fitted normals hides from each pixel</source>
        <translation>die LEDs auslassen, die das Relief der gefitteten Normalen vor jedem Pixel verbirgt</translation>
    </message>
    <message>
        <source>Cast shadows</source>
        <translation>Schlagschatten</translation>
    </message>
    <message>
        <source>with --cast-shadows on: the shadow-ratio test only for the LEDs less than this many degrees above the fitted relief&apos;s horizon (0: for all LEDs)</source>
        <translation>mit --cast-shadows on: der Schattenverhältnistest nur für die LEDs, die weniger als so viele Grad über dem Horizont des gefitteten Reliefs stehen (0: für alle LEDs)</translation>
    </message>
    <message>
        <source>Ratio test near the horizon</source>
        <translation>Verhältnistest nahe dem Horizont</translation>
    </message>
    <message>
        <source>automatic (where it lowers the error)</source>
        <translation>automatisch (wo es den Fehler senkt)</translation>
    </message>
    <message>
        <source>on</source>
        <translation>an</translation>
    </message>
    <message>
        <source>off</source>
        <translation>aus</translation>
    </message>
    <message>
        <source>model the dome&apos;s stray light; auto: when it lowers the CV error on the sample by over 1 %</source>
        <translation>das Streulicht der Kuppel modellieren; auto: wenn es den CV-Fehler auf der Stichprobe um über 1 % senkt</translation>
    </message>
    <message>
        <source>Stray light</source>
        <translation>Streulicht</translation>
    </message>
    <message>
        <source>one NDF per basis (the paper&apos;s model) or one per colour channel</source>
        <translation>eine NDF je Basis (das Modell des Papers) oder eine je Farbkanal</translation>
    </message>
    <message>
        <source>NDF</source>
        <translation>NDF</translation>
    </message>
    <message>
        <source>one per basis (the paper)</source>
        <translation>eine je Basis (das Paper)</translation>
    </message>
    <message>
        <source>one per colour channel</source>
        <translation>eine je Farbkanal</translation>
    </message>
    <message>
        <source>one constant Fresnel colour per basis (the paper&apos;s model) or that colour times 1 + s (1 - cos theta_d), s fitted per basis</source>
        <translation>eine konstante Fresnel-Farbe je Basis (das Modell des Papers) oder diese Farbe mal 1 + s (1 - cos theta_d), s je Basis gefittet</translation>
    </message>
    <message>
        <source>Fresnel</source>
        <translation>Fresnel</translation>
    </message>
    <message>
        <source>one colour per basis (the paper)</source>
        <translation>eine Farbe je Basis (das Paper)</translation>
    </message>
    <message>
        <source>rising with the angle between light and half vector</source>
        <translation>steigend mit dem Winkel zwischen Licht und Halbvektor</translation>
    </message>
</context>
<context>
    <name>md::widgets::BasisLobeView</name>
    <message>
        <source>BRDF (1/sr)</source>
        <translation>BRDF (1/sr)</translation>
    </message>
    <message>
        <source>light %1° from the normal, azimuth %2°; peak %3 /sr</source>
        <translation>Licht %1° von der Normalen, Azimut %2°; Spitze %3 /sr</translation>
    </message>
</context>
<context>
    <name>md::widgets::BrdfColumn</name>
    <message>
        <source>135° slice (light at 45°, green)</source>
        <translation>135°-Schnitt (Licht bei 45°, grün)</translation>
    </message>
    <message>
        <source>view angle (°)</source>
        <translation>Blickwinkel (°)</translation>
    </message>
    <message>
        <source>BRDF (1/sr)</source>
        <translation>BRDF (1/sr)</translation>
    </message>
    <message>
        <source>Diffuse albedo %1, %2, %3
Specular %4
Fresnel %5, %6, %7
θh–θd image: φd = 90°, log colour over 3 decades</source>
        <translation>Diffuse Albedo %1, %2, %3
Spiegelnd %4
Fresnel %5, %6, %7
θh–θd-Bild: φd = 90°, logarithmische Farbe über 3 Dekaden</translation>
    </message>
</context>
<context>
    <name>md::widgets::BrdfPanel</name>
    <message>
        <source>The light&apos;s angle from the normal</source>
        <translation>Der Winkel des Lichts zur Normalen</translation>
    </message>
    <message>
        <source>The light&apos;s azimuth from +x</source>
        <translation>Der Azimut des Lichts ab +x</translation>
    </message>
    <message>
        <source>Light θ</source>
        <translation>Licht θ</translation>
    </message>
    <message>
        <source>φ</source>
        <translation>φ</translation>
    </message>
</context>
<context>
    <name>md::widgets::DomeView</name>
    <message>
        <source>%1 of %2 LEDs lit</source>
        <translation>%1 von %2 LEDs leuchten</translation>
    </message>
</context>
<context>
    <name>md::widgets::FitInspector</name>
    <message>
        <source>weights of basis %1</source>
        <translation>Gewichte der Basis %1</translation>
    </message>
    <message>
        <source>Inspecting pixel (%1, %2)...</source>
        <translation>Pixel (%1, %2) wird untersucht...</translation>
    </message>
    <message>
        <source>basis %1</source>
        <translation>Basis %1</translation>
    </message>
    <message>
        <source>predicted</source>
        <translation>vorhergesagt</translation>
    </message>
    <message>
        <source>observed (training)</source>
        <translation>gemessen (Training)</translation>
    </message>
    <message>
        <source>observed (held out)</source>
        <translation>gemessen (zurückgehalten)</translation>
    </message>
    <message>
        <source>left out (saturated, shadowed)</source>
        <translation>ausgelassen (gesättigt, verschattet)</translation>
    </message>
    <message>
        <source>luminance (DN/s)</source>
        <translation>Leuchtdichte (DN/s)</translation>
    </message>
    <message>
        <source>Pixel (%1, %2): normal (%3), tilt %4°; weights %5.
Error: training %6 % (%7 values), held out %8 % (%9 values); left out: %10 saturated, %11 cast-shadowed.</source>
        <translation>Pixel (%1, %2): Normale (%3), Neigung %4°; Gewichte %5.
Fehler: Training %6 % (%7 Werte), zurückgehalten %8 % (%9 Werte); ausgelassen: %10 gesättigt, %11 im Schlagschatten.</translation>
    </message>
    <message>
        <source>Open a session to inspect its SVBRDF fit.</source>
        <translation>Eine Sitzung öffnen, um ihren SVBRDF-Fit zu untersuchen.</translation>
    </message>
    <message>
        <source>Loading the fit...</source>
        <translation>Der Fit wird geladen...</translation>
    </message>
    <message>
        <source>The fit could not be loaded:
%1</source>
        <translation>Der Fit konnte nicht geladen werden:
%1</translation>
    </message>
    <message numerus="yes">
        <source>%n basis BRDF(s), %1 x %2 px, %3 point lights (%4 held out).</source>
        <translation>
            <numerusform>%n Basis-BRDF, %1 x %2 px, %3 Punktlichter (%4 zurückgehalten).</numerusform>
            <numerusform>%n Basis-BRDFs, %1 x %2 px, %3 Punktlichter (%4 zurückgehalten).</numerusform>
        </translation>
    </message>
    <message numerus="yes">
        <source>%n iteration(s)</source>
        <translation>
            <numerusform>%n Iteration</numerusform>
            <numerusform>%n Iterationen</numerusform>
        </translation>
    </message>
    <message>
        <source>stopped: %1</source>
        <translation>beendet: %1</translation>
    </message>
    <message>
        <source>%1 s</source>
        <translation>%1 s</translation>
    </message>
    <message>
        <source>Click a pixel in the Image panel to inspect it; double-click a basis for its weight map.</source>
        <translation>Ein Pixel in der Bildansicht anklicken, um es zu untersuchen; eine Basis doppelt anklicken für ihre Gewichtskarte.</translation>
    </message>
    <message>
        <source>Bases</source>
        <translation>Basen</translation>
    </message>
    <message>
        <source>Pixel</source>
        <translation>Pixel</translation>
    </message>
    <message>
        <source>Basis</source>
        <translation>Basis</translation>
    </message>
    <message>
        <source>Diffuse albedo (RGB)</source>
        <translation>Diffuse Albedo (RGB)</translation>
    </message>
    <message>
        <source>Specular</source>
        <translation>Spiegelnd</translation>
    </message>
    <message>
        <source>Fresnel (RGB)</source>
        <translation>Fresnel (RGB)</translation>
    </message>
    <message>
        <source>Lobe half width</source>
        <translation>Halbe Keulenbreite</translation>
    </message>
    <message>
        <source>Dominates</source>
        <translation>Überwiegt</translation>
    </message>
    <message>
        <source>theta_h (degrees)</source>
        <translation>theta_h (Grad)</translation>
    </message>
    <message>
        <source>NDF D (1/sr)</source>
        <translation>NDF D (1/sr)</translation>
    </message>
    <message>
        <source>Inspect</source>
        <translation>Untersuchen</translation>
    </message>
    <message>
        <source>theta_d (degrees)</source>
        <translation>theta_d (Grad)</translation>
    </message>
    <message>
        <source>theta_i (degrees)</source>
        <translation>theta_i (Grad)</translation>
    </message>
    <message>
        <source>light index</source>
        <translation>Lichtindex</translation>
    </message>
    <message>
        <source>log scale</source>
        <translation>logarithmisch</translation>
    </message>
    <message>
        <source>relit: azimuth %1°, elevation %2°</source>
        <translation>neu beleuchtet: Azimut %1°, Elevation %2°</translation>
    </message>
    <message>
        <source>Rendering...</source>
        <translation>Wird gerendert...</translation>
    </message>
    <message>
        <source>%1: shown in the Image panel.</source>
        <translation>%1: in der Bildansicht gezeigt.</translation>
    </message>
    <message>
        <source>Relight</source>
        <translation>Neu beleuchten</translation>
    </message>
    <message>
        <source>Render</source>
        <translation>Rendern</translation>
    </message>
    <message>
        <source>Azimuth (from +x toward +y):</source>
        <translation>Azimut (von +x nach +y):</translation>
    </message>
    <message>
        <source>Elevation (above the stage):</source>
        <translation>Elevation (über dem Tisch):</translation>
    </message>
    <message>
        <source>A distant white light of unit intensity from this direction, seen from the rig&apos;s camera; the picture opens in the Image panel.</source>
        <translation>Ein fernes weißes Licht der Stärke 1 aus dieser Richtung, gesehen von der Kamera des Aufbaus; das Bild öffnet sich in der Bildansicht.</translation>
    </message>
    <message>
        <source>Ground truth: %1; the fitted normal is %2° from the true one.</source>
        <translation>Referenz: %1; die gefittete Normale liegt %2° von der wahren entfernt.</translation>
    </message>
    <message>
        <source>training RMSE</source>
        <translation>RMSE Training</translation>
    </message>
    <message>
        <source>10-fold CV RMSE</source>
        <translation>RMSE 10-fache Kreuzvalidierung</translation>
    </message>
    <message>
        <source>held-out RMSE</source>
        <translation>RMSE zurückgehalten</translation>
    </message>
    <message>
        <source>CV RMSE, discarded iteration</source>
        <translation>RMSE Kreuzvalidierung, verworfene Iteration</translation>
    </message>
    <message>
        <source>iteration</source>
        <translation>Iteration</translation>
    </message>
    <message>
        <source>RMSE (DN/s)</source>
        <translation>RMSE (DN/s)</translation>
    </message>
    <message numerus="yes">
        <source>%n kept iteration(s)</source>
        <translation>
            <numerusform>%n behaltene Iteration</numerusform>
            <numerusform>%n behaltene Iterationen</numerusform>
        </translation>
    </message>
    <message>
        <source>CV error of the K sweep</source>
        <translation>Kreuzvalidierungsfehler über K</translation>
    </message>
    <message>
        <source>number of bases K</source>
        <translation>Anzahl der Basen K</translation>
    </message>
    <message>
        <source>CV error</source>
        <translation>Kreuzvalidierungsfehler</translation>
    </message>
    <message>
        <source>K was set, not chosen by cross-validation (no K sweep in fit.json)</source>
        <translation>K wurde vorgegeben, nicht durch Kreuzvalidierung gewählt (kein K-Durchlauf in fit.json)</translation>
    </message>
    <message>
        <source>Convergence</source>
        <translation>Konvergenz</translation>
    </message>
    <message>
        <source>K chosen by cross-validation</source>
        <translation>K nach Kreuzvalidierung</translation>
    </message>
    <message>
        <source>K of the fit (small-material check)</source>
        <translation>K des Fits (Prüfung auf kleine Materialien)</translation>
    </message>
    <message>
        <source>the K sweep&apos;s CV error is lowest at K = %1 (of %2 to %3); cross-validation chose K = %4, the smallest within %5 % of it</source>
        <translation>der CV-Fehler der K-Reihe ist bei K = %1 am kleinsten (von %2 bis %3); die Kreuzvalidierung wählte K = %4, das kleinste innerhalb von %5 % davon</translation>
    </message>
    <message>
        <source>K = %1 for a material on %2 % of the pixels (its error %3 % without, %4 % with its own basis)</source>
        <translation>K = %1 für ein Material auf %2 % der Pixel (sein Fehler %3 % ohne, %4 % mit eigener Basis)</translation>
    </message>
    <message numerus="yes">
        <source>the small-material check added %n basis(es): %1</source>
        <translation>
            <numerusform>die Prüfung auf kleine Materialien fügte %n Basis hinzu: %1</numerusform>
            <numerusform>die Prüfung auf kleine Materialien fügte %n Basen hinzu: %1</numerusform>
        </translation>
    </message>
    <message>
        <source>the fit has K = %1</source>
        <translation>der Fit hat K = %1</translation>
    </message>
    <message>
        <source>This session has no SVBRDF fit yet. Fit one with Process ▸ Fit SVBRDF... (after Process ▸ Compute Normals); it is shown here when it is done.</source>
        <translation>Diese Sitzung hat noch keinen SVBRDF-Fit. Erstellen Sie einen mit Verarbeiten ▸ SVBRDF fitten... (nach Verarbeiten ▸ Normalen berechnen); er erscheint hier, sobald er fertig ist.</translation>
    </message>
</context>
<context>
    <name>md::widgets::FitOptionsDialog</name>
    <message>
        <source>Fit SVBRDF</source>
        <translation>SVBRDF fitten</translation>
    </message>
    <message>
        <source>automatic (cross-validation)</source>
        <translation>automatisch (Kreuzvalidierung)</translation>
    </message>
    <message>
        <source>Fit</source>
        <translation>Fitten</translation>
    </message>
    <message>
        <source>Paper&apos;s Model</source>
        <translation>Modell des Papers</translation>
    </message>
    <message>
        <source>The model and protocol of Nam et al. 2016 alone: no stray-light model, no cast shadows, one prior width, one NDF and a constant Fresnel colour per basis.</source>
        <translation>Nur Modell und Protokoll von Nam et al. 2016: kein Streulichtmodell, keine Schlagschatten, eine Priorbreite, eine NDF und eine konstante Fresnel-Farbe je Basis.</translation>
    </message>
    <message>
        <source>These options cannot be fitted: %1</source>
        <translation>Mit diesen Optionen kann nicht gefittet werden: %1</translation>
    </message>
</context>
<context>
    <name>md::widgets::HeightPanel</name>
    <message>
        <source>distance (µm)</source>
        <translation>Abstand (µm)</translation>
    </message>
    <message>
        <source>height (µm)</source>
        <translation>Höhe (µm)</translation>
    </message>
    <message>
        <source>Profile</source>
        <translation>Profil</translation>
    </message>
    <message>
        <source>Height</source>
        <translation>Höhe</translation>
    </message>
    <message>
        <source>Albedo</source>
        <translation>Albedo</translation>
    </message>
    <message>
        <source>Relit image</source>
        <translation>Neu beleuchtetes Bild</translation>
    </message>
    <message>
        <source>Normal map</source>
        <translation>Normalenkarte</translation>
    </message>
    <message>
        <source>Vertical exaggeration (1 = true scale)</source>
        <translation>Vertikale Überhöhung (1 = wahrer Maßstab)</translation>
    </message>
    <message>
        <source>Light azimuth (degrees from +x)</source>
        <translation>Azimut des Lichts (Grad ab +x)</translation>
    </message>
    <message>
        <source>Light elevation (degrees above the sample plane)</source>
        <translation>Höhe des Lichts (Grad über der Probenebene)</translation>
    </message>
    <message>
        <source>Rotate</source>
        <translation>Drehen</translation>
    </message>
    <message>
        <source>Drag to turn the surface, right-drag or wheel to zoom</source>
        <translation>Ziehen dreht die Oberfläche, Ziehen mit rechter Taste oder Mausrad zoomt</translation>
    </message>
    <message>
        <source>Pick</source>
        <translation>Punkt</translation>
    </message>
    <message>
        <source>Click a point: x, y and its height in µm</source>
        <translation>Einen Punkt anklicken: x, y und seine Höhe in µm</translation>
    </message>
    <message>
        <source>Drag a line on the surface: its heights against distance</source>
        <translation>Eine Linie auf der Oberfläche ziehen: ihre Höhen über dem Abstand</translation>
    </message>
    <message>
        <source>Top view</source>
        <translation>Draufsicht</translation>
    </message>
    <message>
        <source>Remove tilt</source>
        <translation>Neigung entfernen</translation>
    </message>
    <message>
        <source>Fit a plane to the whole map and subtract it</source>
        <translation>Eine Ebene an die ganze Karte anpassen und abziehen</translation>
    </message>
    <message>
        <source>Tilt through 3 picks</source>
        <translation>Neigung durch 3 Punkte</translation>
    </message>
    <message>
        <source>Subtract the plane through the last three picked points</source>
        <translation>Die Ebene durch die letzten drei gewählten Punkte abziehen</translation>
    </message>
    <message>
        <source>Restore</source>
        <translation>Wiederherstellen</translation>
    </message>
    <message>
        <source>Show the heights as loaded</source>
        <translation>Die Höhen wie geladen zeigen</translation>
    </message>
    <message>
        <source>Colour</source>
        <translation>Farbe</translation>
    </message>
    <message>
        <source>Vertical</source>
        <translation>Vertikal</translation>
    </message>
    <message>
        <source>Light azimuth</source>
        <translation>Licht-Azimut</translation>
    </message>
    <message>
        <source>elevation</source>
        <translation>Höhe</translation>
    </message>
    <message>
        <source>3D view</source>
        <translation>3D-Ansicht</translation>
    </message>
    <message>
        <source>Heights as loaded</source>
        <translation>Höhen wie geladen</translation>
    </message>
    <message>
        <source>x %1 µm, y %2 µm, height %3 µm (%4 of 3 points for a tilt)</source>
        <translation>x %1 µm, y %2 µm, Höhe %3 µm (%4 von 3 Punkten für eine Neigung)</translation>
    </message>
    <message>
        <source>Removed a plane tilted %1° (rms now %2 µm)</source>
        <translation>Eine um %1° geneigte Ebene entfernt (RMS jetzt %2 µm)</translation>
    </message>
    <message>
        <source>height</source>
        <translation>Höhe</translation>
    </message>
</context>
<context>
    <name>md::widgets::HeightView</name>
    <message>
        <source>height (µm)</source>
        <translation>Höhe (µm)</translation>
    </message>
    <message>
        <source>no height map</source>
        <translation>keine Höhenkarte</translation>
    </message>
    <message>
        <source>%1 x %2 px at %3 µm/px, relief %4 µm, vertical ×%5</source>
        <translation>%1 x %2 px bei %3 µm/px, Relief %4 µm, vertikal ×%5</translation>
    </message>
</context>
<context>
    <name>md::widgets::ImageView</name>
    <message>
        <source>No image</source>
        <translation>Kein Bild</translation>
    </message>
    <message>
        <source>%1  %2 x %3, %4 channel(s)</source>
        <translation>%1  %2 × %3, %4 Kanal/Kanäle</translation>
    </message>
    <message>
        <source>%1  pixel (%2, %3): %4</source>
        <translation>%1  Pixel (%2, %3): %4</translation>
    </message>
    <message>
        <source>Radiance (sRGB)</source>
        <translation>Strahldichte (sRGB)</translation>
    </message>
    <message>
        <source>Normals (false colour)</source>
        <translation>Normalen (Falschfarben)</translation>
    </message>
    <message>
        <source>Auto</source>
        <translation>Automatisch</translation>
    </message>
    <message>
        <source>height</source>
        <translation>Höhe</translation>
    </message>
    <message>
        <source>%1  %2 x %3; height %4 to %5</source>
        <translation>%1  %2 x %3; Höhe %4 bis %5</translation>
    </message>
    <message>
        <source>Height (colour scale)</source>
        <translation>Höhe (Farbskala)</translation>
    </message>
    <message>
        <source>EV:</source>
        <translation>LW:</translation>
    </message>
    <message>
        <source>Exposure in stops (EV) for radiance images</source>
        <translation>Belichtung in Blendenstufen (LW) für Strahldichtebilder</translation>
    </message>
</context>
<context>
    <name>md::widgets::LiveView</name>
    <message>
        <source>%1 mm</source>
        <translation>%1 mm</translation>
    </message>
    <message>
        <source>%1 µm</source>
        <translation>%1 µm</translation>
    </message>
    <message>
        <source>Snapshot saved: %1</source>
        <translation>Schnappschuss gespeichert: %1</translation>
    </message>
    <message>
        <source>Snapshot failed: %1</source>
        <translation>Schnappschuss fehlgeschlagen: %1</translation>
    </message>
    <message>
        <source>No open camera</source>
        <translation>Keine Kamera geöffnet</translation>
    </message>
    <message>
        <source>Streaming from %1</source>
        <translation>Stream von %1</translation>
    </message>
    <message>
        <source>Clipped: %1 %</source>
        <translation>Übersteuert: %1 %</translation>
    </message>
    <message>
        <source>Focus: %1</source>
        <translation>Fokus: %1</translation>
    </message>
    <message>
        <source>Cannot show the frame: %1</source>
        <translation>Das Bild kann nicht gezeigt werden: %1</translation>
    </message>
    <message>
        <source>%1 fps, %2 frames shown</source>
        <translation>%1 fps, %2 Bilder gezeigt</translation>
    </message>
    <message>
        <source>Dropped: %1 by the camera, %2 by the display</source>
        <translation>Verworfen: %1 von der Kamera, %2 von der Anzeige</translation>
    </message>
    <message>
        <source>No frame to save yet</source>
        <translation>Noch kein Bild zum Speichern</translation>
    </message>
    <message>
        <source>OpenCV could not encode %1</source>
        <translation>OpenCV konnte %1 nicht kodieren</translation>
    </message>
    <message>
        <source>Unknown image type &quot;%1&quot;: use .exr, .tif, .tiff or .png</source>
        <translation>Unbekannter Bildtyp „%1“: .exr, .tif, .tiff oder .png verwenden</translation>
    </message>
    <message>
        <source>A snapshot is still being written</source>
        <translation>Ein Schnappschuss wird noch geschrieben</translation>
    </message>
    <message>
        <source>Save Snapshot</source>
        <translation>Schnappschuss speichern</translation>
    </message>
    <message>
        <source>OpenEXR, linear float (*.exr);;TIFF, 16-bit raw counts (*.tif *.tiff);;PNG, 16-bit raw counts (*.png)</source>
        <translation>OpenEXR, linear Float (*.exr);;TIFF, 16-Bit-Rohwerte (*.tif *.tiff);;PNG, 16-Bit-Rohwerte (*.png)</translation>
    </message>
    <message>
        <source>Saving %1 ...</source>
        <translation>%1 wird gespeichert ...</translation>
    </message>
    <message>
        <source>Start</source>
        <translation>Starten</translation>
    </message>
    <message>
        <source>Stop</source>
        <translation>Stopp</translation>
    </message>
    <message>
        <source>Fit</source>
        <translation>Einpassen</translation>
    </message>
    <message>
        <source>1:1</source>
        <translation>1:1</translation>
    </message>
    <message>
        <source>Snapshot...</source>
        <translation>Schnappschuss...</translation>
    </message>
    <message>
        <source>Start the camera&apos;s stream</source>
        <translation>Den Stream der Kamera starten</translation>
    </message>
    <message>
        <source>Stop the camera&apos;s stream</source>
        <translation>Den Stream der Kamera anhalten</translation>
    </message>
    <message>
        <source>Show the whole frame (double-click the picture)</source>
        <translation>Das ganze Bild zeigen (Doppelklick auf das Bild)</translation>
    </message>
    <message>
        <source>One frame pixel per screen pixel</source>
        <translation>Ein Bildpixel je Bildschirmpixel</translation>
    </message>
    <message>
        <source>Save the last raw frame: .exr linear float, .tif/.png 16-bit raw counts</source>
        <translation>Das letzte Rohbild speichern: .exr linear Float, .tif/.png 16-Bit-Rohwerte</translation>
    </message>
    <message>
        <source>Show clipped</source>
        <translation>Übersteuerung zeigen</translation>
    </message>
    <message>
        <source>Paint pixels at the format&apos;s maximum code in magenta</source>
        <translation>Pixel mit dem Höchstwert des Formats magenta einfärben</translation>
    </message>
    <message>
        <source>Tenengrad (Sobel gradient energy)</source>
        <translation>Tenengrad (Sobel-Gradientenenergie)</translation>
    </message>
    <message>
        <source>Variance of the Laplacian</source>
        <translation>Varianz des Laplace-Operators</translation>
    </message>
    <message>
        <source>Focus measure of the dashed region (default: the central quarter)</source>
        <translation>Fokusmaß des gestrichelten Bereichs (Vorgabe: das mittlere Viertel)</translation>
    </message>
    <message>
        <source>Exposure:</source>
        <translation>Belichtung:</translation>
    </message>
    <message>
        <source> µs</source>
        <translation> µs</translation>
    </message>
    <message>
        <source>Gain:</source>
        <translation>Verstärkung:</translation>
    </message>
    <message>
        <source>Last frame</source>
        <translation>Letztes Bild</translation>
    </message>
    <message>
        <source>No frame: open a camera and press Start</source>
        <translation>Kein Bild: eine Kamera öffnen und Starten drücken</translation>
    </message>
    <message>
        <source>Wheel: zoom around the cursor; drag: pan; double-click: fit</source>
        <translation>Mausrad: um den Cursor zoomen; Ziehen: verschieben; Doppelklick: einpassen</translation>
    </message>
</context>
<context>
    <name>md::widgets::LogPanel</name>
    <message>
        <source>Debug</source>
        <translation>Debug</translation>
    </message>
    <message>
        <source>Info</source>
        <translation>Info</translation>
    </message>
    <message>
        <source>Warning</source>
        <translation>Warnung</translation>
    </message>
    <message>
        <source>Error</source>
        <translation>Fehler</translation>
    </message>
    <message>
        <source>Time</source>
        <translation>Zeit</translation>
    </message>
    <message>
        <source>Level</source>
        <translation>Stufe</translation>
    </message>
    <message>
        <source>Module</source>
        <translation>Modul</translation>
    </message>
    <message>
        <source>Message</source>
        <translation>Meldung</translation>
    </message>
    <message numerus="yes">
        <source>%n warning(s)</source>
        <translation>
            <numerusform>%n Warnung</numerusform>
            <numerusform>%n Warnungen</numerusform>
        </translation>
    </message>
    <message numerus="yes">
        <source>%n error(s)</source>
        <translation>
            <numerusform>%n Fehler</numerusform>
            <numerusform>%n Fehler</numerusform>
        </translation>
    </message>
    <message>
        <source>All messages</source>
        <translation>Alle Meldungen</translation>
    </message>
    <message>
        <source>Info and above</source>
        <translation>Info und höher</translation>
    </message>
    <message>
        <source>Warnings and errors</source>
        <translation>Warnungen und Fehler</translation>
    </message>
    <message>
        <source>Errors only</source>
        <translation>Nur Fehler</translation>
    </message>
    <message>
        <source>Filter by module or text</source>
        <translation>Nach Modul oder Text filtern</translation>
    </message>
</context>
<context>
    <name>md::widgets::MaterialEditor</name>
    <message>
        <source>Materials</source>
        <translation>Materialien</translation>
    </message>
    <message>
        <source>Basis</source>
        <translation>Basis</translation>
    </message>
    <message>
        <source>Weight map</source>
        <translation>Gewichtskarte</translation>
    </message>
    <message>
        <source>Normals</source>
        <translation>Normalen</translation>
    </message>
    <message>
        <source>Tiling</source>
        <translation>Kacheln</translation>
    </message>
    <message>
        <source>Edit list</source>
        <translation>Bearbeitungsliste</translation>
    </message>
    <message>
        <source>Basis:</source>
        <translation>Basis:</translation>
    </message>
    <message>
        <source>Colours:</source>
        <translation>Farben:</translation>
    </message>
    <message>
        <source>Specular weight ×</source>
        <translation>Spiegelgewicht ×</translation>
    </message>
    <message>
        <source>Roughness ×</source>
        <translation>Rauheit ×</translation>
    </message>
    <message>
        <source>Swap with:</source>
        <translation>Tauschen mit:</translation>
    </message>
    <message>
        <source>Brush radius (px):</source>
        <translation>Pinselradius (px):</translation>
    </message>
    <message>
        <source>share</source>
        <translation>Anteil</translation>
    </message>
    <message>
        <source>Threshold below:</source>
        <translation>Schwelle unter:</translation>
    </message>
    <message>
        <source>Relief ×</source>
        <translation>Relief ×</translation>
    </message>
    <message>
        <source>Smooth, sigma (px):</source>
        <translation>Glätten, Sigma (px):</translation>
    </message>
    <message>
        <source>Tiles:</source>
        <translation>Kacheln:</translation>
    </message>
    <message>
        <source>by</source>
        <translation>mal</translation>
    </message>
    <message>
        <source>Albedo…</source>
        <translation>Albedo…</translation>
    </message>
    <message>
        <source>Fresnel…</source>
        <translation>Fresnel…</translation>
    </message>
    <message>
        <source>Apply scales</source>
        <translation>Faktoren anwenden</translation>
    </message>
    <message>
        <source>Swap</source>
        <translation>Tauschen</translation>
    </message>
    <message>
        <source>Threshold</source>
        <translation>Schwelle anwenden</translation>
    </message>
    <message>
        <source>Scale relief</source>
        <translation>Relief skalieren</translation>
    </message>
    <message>
        <source>Smooth</source>
        <translation>Glätten</translation>
    </message>
    <message>
        <source>Flatten</source>
        <translation>Einebnen</translation>
    </message>
    <message>
        <source>mirrored</source>
        <translation>gespiegelt</translation>
    </message>
    <message>
        <source>Tile</source>
        <translation>Kacheln</translation>
    </message>
    <message>
        <source>Undo</source>
        <translation>Rückgängig</translation>
    </message>
    <message>
        <source>Redo</source>
        <translation>Wiederholen</translation>
    </message>
    <message>
        <source>Save</source>
        <translation>Speichern</translation>
    </message>
    <message>
        <source>Undo material edit</source>
        <translation>Materialänderung rückgängig</translation>
    </message>
    <message>
        <source>Redo material edit</source>
        <translation>Materialänderung wiederholen</translation>
    </message>
    <message>
        <source>&lt;fit as fitted&gt;</source>
        <translation>&lt;Fit wie angepasst&gt;</translation>
    </message>
    <message>
        <source>Drag to paint the basis&apos;s share of the weight with the brush</source>
        <translation>Ziehen malt mit dem Pinsel den Anteil der Basis am Gewicht</translation>
    </message>
    <message>
        <source>Reading the fit…</source>
        <translation>Fit wird gelesen…</translation>
    </message>
    <message>
        <source>The saved edit list was not applied: %1</source>
        <translation>Die gespeicherte Bearbeitungsliste wurde nicht angewendet: %1</translation>
    </message>
    <message>
        <source>The session has no fit to edit (run Process &gt; Fit SVBRDF).</source>
        <translation>Die Sitzung hat keinen Fit zum Bearbeiten (Verarbeiten &gt; SVBRDF fitten).</translation>
    </message>
    <message>
        <source>Basis %1</source>
        <translation>Basis %1</translation>
    </message>
    <message>
        <source>No fit to edit.</source>
        <translation>Kein Fit zum Bearbeiten.</translation>
    </message>
    <message>
        <source>No fit: open a session with a fit.</source>
        <translation>Kein Fit: eine Sitzung mit Fit öffnen.</translation>
    </message>
    <message numerus="yes">
        <source>%1 x %2 pixels, %3 bases; %n edit(s)</source>
        <translation>
            <numerusform>%1 x %2 Pixel, %3 Basen; %n Änderung</numerusform>
            <numerusform>%1 x %2 Pixel, %3 Basen; %n Änderungen</numerusform>
        </translation>
    </message>
    <message>
        <source>saved in %1</source>
        <translation>gespeichert in %1</translation>
    </message>
    <message>
        <source>not saved</source>
        <translation>nicht gespeichert</translation>
    </message>
    <message>
        <source>Albedo of basis %1</source>
        <translation>Albedo der Basis %1</translation>
    </message>
    <message>
        <source>Basis %1: albedo</source>
        <translation>Basis %1: Albedo</translation>
    </message>
    <message>
        <source>Fresnel colour of basis %1</source>
        <translation>Fresnel-Farbe der Basis %1</translation>
    </message>
    <message>
        <source>Basis %1: Fresnel colour</source>
        <translation>Basis %1: Fresnel-Farbe</translation>
    </message>
    <message>
        <source>Basis %1: specular × %2, roughness × %3</source>
        <translation>Basis %1: Spiegelgewicht × %2, Rauheit × %3</translation>
    </message>
    <message>
        <source>Swap bases %1 and %2</source>
        <translation>Basen %1 und %2 getauscht</translation>
    </message>
    <message>
        <source>Basis %1: weights below %2 removed</source>
        <translation>Basis %1: Gewichte unter %2 entfernt</translation>
    </message>
    <message>
        <source>Relief × %1</source>
        <translation>Relief × %1</translation>
    </message>
    <message>
        <source>Normals smoothed (%1 px)</source>
        <translation>Normalen geglättet (%1 px)</translation>
    </message>
    <message>
        <source>Normals flattened</source>
        <translation>Normalen eingeebnet</translation>
    </message>
    <message>
        <source>Tiled %1 x %2</source>
        <translation>Gekachelt %1 x %2</translation>
    </message>
    <message>
        <source>Basis %1: weights painted (share %2)</source>
        <translation>Basis %1: Gewichte gemalt (Anteil %2)</translation>
    </message>
    <message>
        <source>No session to save the edits in.</source>
        <translation>Keine Sitzung, in der die Änderungen gespeichert werden können.</translation>
    </message>
    <message>
        <source>The edits were not saved: %1</source>
        <translation>Die Änderungen wurden nicht gespeichert: %1</translation>
    </message>
    <message>
        <source>Basis %1 replaced</source>
        <translation>Basis %1 ersetzt</translation>
    </message>
    <message>
        <source>Other material:</source>
        <translation>Anderes Material:</translation>
    </message>
    <message>
        <source>Replace from another fit…</source>
        <translation>Aus anderem Fit ersetzen…</translation>
    </message>
    <message>
        <source>Bases of Another Fit</source>
        <translation>Basen eines anderen Fits</translation>
    </message>
    <message>
        <source>Fitted bases (bases.json);;JSON files (*.json)</source>
        <translation>Angepasste Basen (bases.json);;JSON-Dateien (*.json)</translation>
    </message>
    <message>
        <source>Basis of %1 to use:</source>
        <translation>Zu verwendende Basis aus %1:</translation>
    </message>
</context>
<context>
    <name>md::widgets::MosaicView</name>
    <message>
        <source>planned</source>
        <translation>geplant</translation>
    </message>
    <message>
        <source>partial</source>
        <translation>unvollständig</translation>
    </message>
    <message>
        <source>failed</source>
        <translation>fehlgeschlagen</translation>
    </message>
    <message>
        <source>captured</source>
        <translation>aufgenommen</translation>
    </message>
    <message>
        <source>fitted</source>
        <translation>angepasst</translation>
    </message>
    <message>
        <source>missing</source>
        <translation>fehlt</translation>
    </message>
    <message>
        <source>invalid</source>
        <translation>ungültig</translation>
    </message>
    <message>
        <source>stage travel</source>
        <translation>Verfahrweg</translation>
    </message>
    <message>
        <source>x %1 mm, y %2 mm</source>
        <translation>x %1 mm, y %2 mm</translation>
    </message>
    <message>
        <source>%1 (row %2, column %3): %4
x %5 mm, y %6 mm</source>
        <translation>%1 (Zeile %2, Spalte %3): %4
x %5 mm, y %6 mm</translation>
    </message>
</context>
<context>
    <name>md::widgets::RelightCanvas</name>
    <message>
        <source>Open a session with a fit, or an RTI file (File &gt; Open RTI...), to relight it here.</source>
        <translation>Eine Sitzung mit Fit oder eine RTI-Datei (Datei &gt; RTI öffnen...) öffnen, um sie hier neu zu beleuchten.</translation>
    </message>
</context>
<context>
    <name>md::widgets::RelightView</name>
    <message>
        <source>Environment Map</source>
        <translation>Umgebungskarte</translation>
    </message>
    <message>
        <source>OpenEXR images (*.exr)</source>
        <translation>OpenEXR-Bilder (*.exr)</translation>
    </message>
    <message>
        <source>Relight</source>
        <translation>Neubeleuchtung</translation>
    </message>
    <message>
        <source>Relit</source>
        <translation>Neu beleuchtet</translation>
    </message>
    <message>
        <source>Specular enhancement</source>
        <translation>Glanzverstärkung</translation>
    </message>
    <message>
        <source>Unsharp mask (luminance)</source>
        <translation>Unscharfmaskierung (Luminanz)</translation>
    </message>
    <message>
        <source>Unsharp mask (normals)</source>
        <translation>Unscharfmaskierung (Normalen)</translation>
    </message>
    <message>
        <source>Diffuse gain</source>
        <translation>Diffuse Verstärkung</translation>
    </message>
    <message>
        <source>All bases</source>
        <translation>Alle Basen</translation>
    </message>
    <message>
        <source>Directional</source>
        <translation>Gerichtet</translation>
    </message>
    <message>
        <source>Point light</source>
        <translation>Punktlicht</translation>
    </message>
    <message>
        <source>Environment map</source>
        <translation>Umgebungskarte</translation>
    </message>
    <message>
        <source>Mode</source>
        <translation>Modus</translation>
    </message>
    <message>
        <source>Basis</source>
        <translation>Basis</translation>
    </message>
    <message>
        <source>Radius</source>
        <translation>Radius</translation>
    </message>
    <message>
        <source>Light</source>
        <translation>Licht</translation>
    </message>
    <message>
        <source>Distance</source>
        <translation>Abstand</translation>
    </message>
    <message>
        <source>Exposure</source>
        <translation>Belichtung</translation>
    </message>
    <message>
        <source>Environment Map...</source>
        <translation>Umgebungskarte...</translation>
    </message>
    <message>
        <source>Snapshot...</source>
        <translation>Schnappschuss...</translation>
    </message>
    <message>
        <source>Save the picture shown as PNG</source>
        <translation>Das gezeigte Bild als PNG speichern</translation>
    </message>
    <message>
        <source>Open RTI...</source>
        <translation>RTI öffnen...</translation>
    </message>
    <message>
        <source>Open a PTM or HSH RTI file made elsewhere and relight it here</source>
        <translation>Eine anderswo erstellte PTM- oder HSH-RTI-Datei öffnen und hier neu beleuchten</translation>
    </message>
    <message>
        <source>Show Session Fit</source>
        <translation>Fit der Sitzung zeigen</translation>
    </message>
    <message>
        <source>Open &amp;RTI...</source>
        <translation>&amp;RTI öffnen...</translation>
    </message>
    <message>
        <source>Relight a PTM (.ptm) or HSH (.rti) file in the Relight panel</source>
        <translation>Eine PTM- (.ptm) oder HSH-Datei (.rti) im Panel Neubeleuchtung neu beleuchten</translation>
    </message>
    <message>
        <source>Sharpen</source>
        <translation>Schärfen</translation>
    </message>
    <message>
        <source>Gain</source>
        <translation>Verstärkung</translation>
    </message>
    <message>
        <source>Amount</source>
        <translation>Stärke</translation>
    </message>
    <message>
        <source>No fit to relight: %1</source>
        <translation>Kein Fit zum Neubeleuchten: %1</translation>
    </message>
    <message>
        <source>Session fit: %1 (%2 bases)</source>
        <translation>Fit der Sitzung: %1 (%2 Basen)</translation>
    </message>
    <message>
        <source>the session has no fit (run Process &gt; Fit SVBRDF)</source>
        <translation>die Sitzung hat keinen Fit (Verarbeiten &gt; SVBRDF fitten)</translation>
    </message>
    <message>
        <source>Basis %1</source>
        <translation>Basis %1</translation>
    </message>
    <message>
        <source>Fit: %1 x %2 pixels, %3 bases</source>
        <translation>Fit: %1 x %2 Pixel, %3 Basen</translation>
    </message>
    <message>
        <source>Could not open %1</source>
        <translation>%1 konnte nicht geöffnet werden</translation>
    </message>
    <message>
        <source>RTI file: %1 (%2 x %3, %4)</source>
        <translation>RTI-Datei: %1 (%2 x %3, %4)</translation>
    </message>
    <message>
        <source>Save Snapshot</source>
        <translation>Schnappschuss speichern</translation>
    </message>
    <message>
        <source>PNG images (*.png)</source>
        <translation>PNG-Bilder (*.png)</translation>
    </message>
    <message>
        <source>Could not write %1</source>
        <translation>%1 konnte nicht geschrieben werden</translation>
    </message>
    <message>
        <source>Open RTI</source>
        <translation>RTI öffnen</translation>
    </message>
    <message>
        <source>RTI files (*.ptm *.rti)</source>
        <translation>RTI-Dateien (*.ptm *.rti)</translation>
    </message>
</context>
<context>
    <name>md::widgets::SessionPanel</name>
    <message>
        <source>point</source>
        <translation>Punkt</translation>
    </message>
    <message>
        <source>pattern</source>
        <translation>Muster</translation>
    </message>
    <message>
        <source>all on</source>
        <translation>alle an</translation>
    </message>
    <message>
        <source>dark</source>
        <translation>dunkel</translation>
    </message>
    <message>
        <source>Could not open the session: %1</source>
        <translation>Die Sitzung konnte nicht geöffnet werden: %1</translation>
    </message>
    <message>
        <source>No session open.</source>
        <translation>Keine Sitzung geöffnet.</translation>
    </message>
    <message>
        <source>&lt;b&gt;%1&lt;/b&gt; — %2%3</source>
        <translation>&lt;b&gt;%1&lt;/b&gt; — %2%3</translation>
    </message>
    <message>
        <source>(unnamed sample)</source>
        <translation>(unbenannte Probe)</translation>
    </message>
    <message>
        <source> (read-only)</source>
        <translation> (schreibgeschützt)</translation>
    </message>
    <message>
        <source>Sample</source>
        <translation>Probe</translation>
    </message>
    <message>
        <source>(unnamed)</source>
        <translation>(unbenannt)</translation>
    </message>
    <message>
        <source>Description</source>
        <translation>Beschreibung</translation>
    </message>
    <message>
        <source>Schema version</source>
        <translation>Schemaversion</translation>
    </message>
    <message>
        <source>Rig</source>
        <translation>Aufbau</translation>
    </message>
    <message>
        <source>LEDs</source>
        <translation>LEDs</translation>
    </message>
    <message>
        <source>Camera</source>
        <translation>Kamera</translation>
    </message>
    <message>
        <source>%1 x %2 px, %3 µm per pixel on the sample, %4x magnification, %5 bit</source>
        <translation>%1 × %2 px, %3 µm je Pixel auf der Probe, %4-fache Vergrößerung, %5 bit</translation>
    </message>
    <message>
        <source>Conditions</source>
        <translation>Beleuchtungen</translation>
    </message>
    <message>
        <source>Ground truth</source>
        <translation>Referenzdaten</translation>
    </message>
    <message>
        <source>yes (simulated session)</source>
        <translation>ja (simulierte Sitzung)</translation>
    </message>
    <message>
        <source>no</source>
        <translation>nein</translation>
    </message>
    <message>
        <source>LED %1</source>
        <translation>LED %1</translation>
    </message>
    <message>
        <source>yes</source>
        <translation>ja</translation>
    </message>
    <message>
        <source>Overview</source>
        <translation>Übersicht</translation>
    </message>
    <message>
        <source>Conditions (%1)</source>
        <translation>Beleuchtungen (%1)</translation>
    </message>
    <message>
        <source>History (%1)</source>
        <translation>Verlauf (%1)</translation>
    </message>
    <message>
        <source>Problems (%1)</source>
        <translation>Probleme (%1)</translation>
    </message>
    <message>
        <source>Condition</source>
        <translation>Beleuchtung</translation>
    </message>
    <message>
        <source>Kind</source>
        <translation>Art</translation>
    </message>
    <message>
        <source>Light</source>
        <translation>Licht</translation>
    </message>
    <message>
        <source>Time (s)</source>
        <translation>Zeit (s)</translation>
    </message>
    <message>
        <source>Exposures (µs)</source>
        <translation>Belichtungen (µs)</translation>
    </message>
    <message>
        <source>HDR</source>
        <translation>HDR</translation>
    </message>
    <message>
        <source>Step</source>
        <translation>Schritt</translation>
    </message>
    <message>
        <source>Time (UTC)</source>
        <translation>Zeit (UTC)</translation>
    </message>
    <message>
        <source>Version</source>
        <translation>Version</translation>
    </message>
    <message>
        <source>Parameters</source>
        <translation>Parameter</translation>
    </message>
    <message>
        <source>File</source>
        <translation>Datei</translation>
    </message>
    <message>
        <source>Field</source>
        <translation>Feld</translation>
    </message>
    <message>
        <source>Reason</source>
        <translation>Grund</translation>
    </message>
    <message>
        <source>%1 point lights</source>
        <translation>%1 punktförmige Lichtquellen</translation>
    </message>
    <message>
        <source>%1 directional lights</source>
        <translation>%1 gerichtete Lichtquellen</translation>
    </message>
</context>
<context>
    <name>md::widgets::ThetaHThetaDImage</name>
    <message>
        <source>θh 0–90° →</source>
        <translation>θh 0–90° →</translation>
    </message>
    <message>
        <source>← θd 0–90°</source>
        <translation>← θd 0–90°</translation>
    </message>
</context>
</TS>
