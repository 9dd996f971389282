#!/usr/bin/env python3
"""Check CCSDS OEM 1.0 (KVN) files against the rules of GMAT's OEM reader.

Usage: oem_gmat_rules.py FILE...

GMAT cannot be run here, so its reader's rules were read from its source
(repository nasa/GMAT, the R2026a-era copies in the code index) and are re-stated
below, each citing the file and function it comes from:
  CCSDSOEMReader.cpp   CCSDSOEMReader::IsValidVersion, CCSDSOEMReader::ParseFile
  CCSDSEMSegment.cpp   CCSDSEMSegment::ParseEpoch, ::SetMetaData, ::Validate, ::AddData
  CCSDSOEMSegment.cpp  CCSDSOEMSegment::Validate, ::AddData, ::GetMetaDataForWriting
  CcsdsEphPropagator.cpp  CcsdsEphPropagator::Initialize, ::BuildCoordinates
  CCSDSEMReader.cpp    CCSDSEMReader::GetSegmentNumber (a segment is found by epoch alone)
(the files' folder in nasa/GMAT was not shown by the index; GMAT keeps its
CCSDS readers among its base utilities).

Each rule prints one line per file: PASS, FAIL (GMAT throws, or would build a
wrong ephemeris) or WARN (worth knowing; does not change the exit status).
Exit status: 0 if no FAIL in any file, 1 otherwise, 2 on usage error.
Only the standard library is used.
"""

import re
import sys

MAX_QUOTES = 3
READER = "CCSDSOEMReader.cpp"
SEGMENT = "CCSDSEMSegment.cpp"
OEMSEG = "CCSDSOEMSegment.cpp"
PROP = "CcsdsEphPropagator.cpp"

# CCSDSEMSegment::SetMetaData: the keys it takes (any other makes ParseFile throw
# "Invalid keyword = value pair" at META_STOP)
META_KEYS = {"COMMENT", "OBJECT_NAME", "OBJECT_ID", "CENTER_NAME", "REF_FRAME", "TIME_SYSTEM", "START_TIME",
             "USEABLE_START_TIME", "USEABLE_STOP_TIME", "STOP_TIME", "INTERPOLATION", "INTERPOLATION_DEGREE"}
# CcsdsEphPropagator::BuildCoordinates: the REF_FRAME values it maps to a GMAT axis system
FRAMES = {"EME2000", "ICRF", "TOD", "TDR", "GRC"}
RE_INT = re.compile(r"^[+-]?\d+$")
RE_REAL = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
MDAYS = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31]


def leap(y):
    return (y % 4 == 0 and y % 100 != 0) or y % 400 == 0


def days_from_civil(y, m, d):
    y -= m <= 2
    era = (y if y >= 0 else y - 399) // 400
    yoe = y - era * 400
    doy = (153 * (m + (-3 if m > 2 else 9)) + 2) // 5 + d - 1
    return era * 146097 + yoe * 365 + yoe // 4 - yoe // 100 + doy - 719468


def parse_epoch(s):
    """CCSDSEMSegment::ParseEpoch: 'YYYY-MM-DDThh:mm:ss[.s]' or 'YYYY-DDDThh:mm:ss[.s]' (a 'T' or 't',
    two ':' in the time part, at least 8 characters after the T; no zone suffix: the seconds are read
    with ToReal). Returns (seconds since 1970, None) or (None, reason)."""
    t = max(s.find("T"), s.find("t")) if ("T" in s or "t" in s) else -1
    if t < 0:
        return None, "no 'T' (ParseEpoch: Missing or incorrectly formatted data Epoch)"
    d, hms = s[:t], s[t + 1:]
    if len(hms) < 8 or hms.count(":") != 2:
        return None, "time part is not hh:mm:ss[.sss]"
    hh, mm, ss = hms[0:2], hms[3:5], hms[6:]
    if not (RE_INT.match(hh) and RE_INT.match(mm) and RE_REAL.match(ss)):
        return None, "time part is not hh:mm:ss[.sss] (a 'Z' or zone is not read)"
    h, mi, sec = int(hh), int(mm), float(ss)
    if h > 23 or mi > 59 or not (0 <= sec < 60):
        return None, "hour, minute or second out of range (UtcDate)"
    dashes = d.count("-")
    if dashes == 2 and len(d) == 10 and RE_INT.match(d[0:4]) and RE_INT.match(d[5:7]) and RE_INT.match(d[8:10]):
        y, mo, dd = int(d[0:4]), int(d[5:7]), int(d[8:10])
        if not (1 <= mo <= 12 and 1 <= dd <= MDAYS[mo - 1] + (1 if mo == 2 and leap(y) else 0)):
            return None, "non-existent calendar date"
        days = days_from_civil(y, mo, dd)
    elif dashes == 1 and len(d) == 8 and RE_INT.match(d[0:4]) and RE_INT.match(d[5:8]):
        y, doy = int(d[0:4]), int(d[5:8])
        if not 1 <= doy <= (366 if leap(y) else 365):
            return None, "non-existent day of year"
        days = days_from_civil(y, 1, 1) + doy - 1
    else:
        return None, "date part is neither YYYY-MM-DD nor YYYY-DDD"
    return days * 86400 + h * 3600 + mi * 60 + sec, None


class Segment:
    def __init__(self, line):
        self.line = line
        self.meta = {}
        self.data = []  # (line, epoch seconds or None, fields)


class Checker:
    def __init__(self, path):
        self.path = path
        self.results = []

    def rule(self, rid, title, source, problems, warn=False):
        self.results.append(("PASS" if not problems else ("WARN" if warn else "FAIL"), rid, title, source, problems))

    def run(self):
        with open(self.path, "r", encoding="ascii", errors="replace", newline="") as f:
            lines = f.read().split("\n")
        if lines and lines[-1] == "":
            lines.pop()
        p_ver, p_hdr, p_hreq, p_date, p_struct, p_comm, p_mkeys, p_ts, p_times = [], [], [], [], [], [], [], [], []
        p_interp, p_fields, p_order, p_span, p_frame, p_center = [], [], [], [], [], []
        w_center, p_objects = [], []

        # R01: ParseFile reads the very first line (no blank skipping) and wants CCSDS_OEM_VERS = v;
        # IsValidVersion accepts 1.0, and 2.0 only in the TESTING run mode (it throws otherwise)
        first = lines[0].split() if lines else []
        if len(first) < 3 or first[0].upper() != "CCSDS_OEM_VERS" or first[1] != "=":
            p_ver.append("line 1: not 'CCSDS_OEM_VERS = <version>' (must be the first line)")
        elif first[2] != "1.0":
            p_ver.append("line 1: version %r: GMAT accepts 1.0 (2.0 only in its TESTING run mode)" % first[2])

        state, header, segs, seen_value = "HEADER", {}, [], False
        for n, raw in enumerate(lines[1:], 2):
            if raw.strip() == "":
                continue  # ParseFile: IsBlank lines are skipped everywhere after the first
            words = raw.split()
            key = words[0].upper()
            if state == "HEADER":
                if key == "META_START":
                    state, seen_value = "META", False
                    segs.append(Segment(n))
                elif key == "COMMENT":
                    if seen_value:
                        p_comm.append("line %d: header COMMENT after CREATION_DATE/ORIGINATOR" % n)
                elif len(words) < 2 or words[1] != "=":
                    p_hdr.append("line %d: not 'KEY = value' (Equal sign missing or incorrect)" % n)
                elif key in ("CREATION_DATE", "ORIGINATOR"):
                    header[key] = (raw.split("=", 1)[1].strip(), n)
                    seen_value = True
                else:
                    p_hdr.append("line %d: %s is not allowed in the header" % (n, words[0]))
            elif state == "META":
                seg = segs[-1]
                if key == "META_STOP":
                    state, seen_value = "DATA", False
                elif key in ("META_START", "COVARIANCE_START", "COVARIANCE_STOP"):
                    p_struct.append("line %d: %s inside a metadata block" % (n, key))
                elif key == "COMMENT":
                    # comments before the first key only; and ParseFile hands a metadata COMMENT to
                    # currentSegment, which is not yet made for the first segment: none at all is safe
                    p_comm.append("line %d: COMMENT in a metadata block (ParseFile gives it to the previous "
                                  "segment, or to none for the first)" % n)
                elif len(words) < 2 or words[1] != "=":
                    p_struct.append("line %d: not 'KEY = value' in metadata" % n)
                else:
                    if key not in META_KEYS:
                        p_mkeys.append("line %d: %s (SetMetaData refuses it)" % (n, words[0]))
                    seg.meta[key] = (raw.split("=", 1)[1].strip(), n)
                    seen_value = True
            elif state == "DATA":
                seg = segs[-1]
                if key == "META_START":
                    state, seen_value = "META", False
                    segs.append(Segment(n))
                elif key in ("META_STOP", "COVARIANCE_STOP"):
                    p_struct.append("line %d: %s in a data block" % (n, key))
                elif key == "COVARIANCE_START":
                    p_struct.append("line %d: covariance (massx writes none; not checked)" % n)
                    state = "COV"
                elif key == "COMMENT":
                    if seen_value:
                        p_comm.append("line %d: COMMENT between ephemeris lines" % n)
                else:
                    seen_value = True
                    ep, why = parse_epoch(words[0])
                    if why:
                        p_times.append("line %d: epoch %r: %s" % (n, words[0], why))
                    # version 1.0: CCSDSOEMSegment's dataSize 6: six reals read with >>
                    if len(words) != 7 or not all(RE_REAL.match(w) for w in words[1:]):
                        p_fields.append("line %d: not an epoch and six numbers (%d fields)" % (n, len(words)))
                    seg.data.append((n, ep, words))
            elif state == "COV" and key == "COVARIANCE_STOP":
                state = "DATA"
        if state == "META":
            p_struct.append("file ends inside a metadata block")
        if not segs:
            p_struct.append("no META_START")

        for k in ("CREATION_DATE", "ORIGINATOR"):
            if k not in header:
                p_hreq.append("%s missing (CCSDS 502.0-B-1 requires it; GMAT's writer writes it)" % k)
        if "CREATION_DATE" in header:
            v, n = header["CREATION_DATE"]
            _, why = parse_epoch(v)
            if why:
                p_date.append("line %d: CREATION_DATE %r: %s" % (n, v, why))

        names = []
        for i, s in enumerate(segs, 1):
            where = "segment %d (line %d)" % (i, s.line)
            m = {k: v for k, (v, _) in s.meta.items()}
            for k in ("OBJECT_NAME", "OBJECT_ID", "CENTER_NAME", "REF_FRAME", "TIME_SYSTEM", "START_TIME", "STOP_TIME"):
                if k not in m:
                    p_mkeys.append("%s: %s missing (required by 502.0-B-1; GMAT's 1.0 writer requires it)" % (where, k))
            if "TIME_SYSTEM" in m and m["TIME_SYSTEM"] != "UTC":
                p_ts.append("%s: TIME_SYSTEM %r (SetMetaData: only UTC)" % (where, m["TIME_SYSTEM"]))
            if m.get("REF_FRAME") not in FRAMES:
                p_frame.append("%s: REF_FRAME %r not one of %s" % (where, m.get("REF_FRAME"), sorted(FRAMES)))
            c = m.get("CENTER_NAME", "")
            if c.upper() != "EARTH":
                p_center.append("%s: CENTER_NAME %r: massx's states are geocentric" % (where, c))
            elif c != "Earth":
                w_center.append("%s: CENTER_NAME %r: GMAT's 1.0 writer writes 'Earth' and BuildCoordinates "
                                "compares with 'Earth' (else it converts through the body of that name)" % (where, c))
            method = m.get("INTERPOLATION", "").upper()
            deg = m.get("INTERPOLATION_DEGREE", "")
            if method not in ("LAGRANGE", "HERMITE"):
                p_interp.append("%s: INTERPOLATION %r: CCSDSOEMSegment::Validate wants LAGRANGE (or HERMITE)"
                                % (where, m.get("INTERPOLATION")))
            elif not RE_INT.match(deg) or not 0 <= int(deg) <= 9:
                p_interp.append("%s: INTERPOLATION_DEGREE %r not an integer 0..9 (CCSDSEMSegment::Validate)"
                                % (where, deg))
            elif int(deg) + 1 > len(s.data):
                p_interp.append("%s: degree %s needs %d points, the segment has %d" % (where, deg, int(deg) + 1,
                                                                                      len(s.data)))
            t0, why0 = parse_epoch(m.get("START_TIME", ""))
            t1, why1 = parse_epoch(m.get("STOP_TIME", ""))
            if why0 or why1:
                p_times.append("%s: START_TIME/STOP_TIME: %s" % (where, why0 or why1))
            elif t0 > t1:
                p_span.append("%s: START_TIME after STOP_TIME" % where)
            last = None
            for n, ep, _ in s.data:
                if ep is None:
                    continue
                if t0 is not None and t1 is not None and not (t0 - 1e-9 <= ep <= t1 + 1e-9):
                    p_span.append("line %d: epoch outside START_TIME..STOP_TIME (AddData)" % n)
                if last is not None and ep <= last:
                    p_order.append("line %d: epoch not after the previous one (AddData: must be increasing)" % n)
                last = ep
            if not s.data:
                p_struct.append("%s: no data lines" % where)
            names.append(m.get("OBJECT_NAME"))
        if len(set(names)) > 1:
            p_objects.append("objects %s in one file" % sorted(set(n for n in names if n)))

        self.rule("G01", "first line is CCSDS_OEM_VERS = 1.0", READER + " ParseFile, IsValidVersion", p_ver)
        self.rule("G02", "header holds only COMMENT, CREATION_DATE, ORIGINATOR (KEY = value)",
                  READER + " ParseFile ('is not allowed in the header')", p_hdr)
        self.rule("G03", "header has CREATION_DATE and ORIGINATOR",
                  "CCSDS 502.0-B-1 header; " + OEMSEG + " GetMetaDataForWriting writes both", p_hreq, warn=False)
        self.rule("G04", "CREATION_DATE is a date ParseEpoch reads (YYYY-MM-DDThh:mm:ss[.s] or YYYY-DDDT..., no Z)",
                  READER + " ParseFile ('CREATION_DATE is invalid') + " + SEGMENT + " ParseEpoch", p_date)
        self.rule("G05", "blocks: header, then (META_START keys META_STOP data lines)+",
                  READER + " ParseFile (Missing META_STOP / missing META_START)", p_struct)
        self.rule("G06", "COMMENT only before the first key of the header and of a data block; none in metadata",
                  READER + " ParseFile (nonCommentFound; the metadata COMMENT goes to currentSegment)", p_comm)
        self.rule("G07", "metadata keys are those SetMetaData takes; the 502.0-B-1 required ones present",
                  SEGMENT + " SetMetaData, ParseFile ('Invalid keyword = value pair'); " + OEMSEG +
                  " GetMetaDataForWriting (RequireValue, 1.0)", p_mkeys)
        self.rule("G08", "TIME_SYSTEM = UTC", SEGMENT + " SetMetaData, Validate", p_ts)
        self.rule("G09", "REF_FRAME is EME2000, ICRF, TOD, TDR or GRC", PROP + " BuildCoordinates", p_frame)
        self.rule("G10", "CENTER_NAME is the Earth", PROP + " BuildCoordinates (ephem.GetCentralBody)", p_center)
        self.rule("G11", "INTERPOLATION = LAGRANGE|HERMITE with INTERPOLATION_DEGREE 0..9, <= points - 1",
                  OEMSEG + " Validate, " + SEGMENT + " Validate (called at META_STOP)", p_interp)
        self.rule("G12", "epochs and START_TIME/STOP_TIME are dates ParseEpoch reads",
                  SEGMENT + " ParseEpoch", p_times)
        self.rule("G13", "data lines: an epoch and six numbers (km, km/s)",
                  READER + " ParseFile (dataSize) + " + OEMSEG + " constructor (1.0: 6), AddData", p_fields)
        self.rule("G14", "epochs strictly increasing within a segment", SEGMENT + " AddData", p_order)
        self.rule("G15", "START_TIME <= epochs <= STOP_TIME", SEGMENT + " Validate, AddData", p_span)
        self.rule("G16", "one object per file",
                  PROP + " Initialize (one Spacecraft, its EphemerisName file); CCSDSEMReader.cpp "
                  "GetSegmentNumber (a segment by epoch alone, never by OBJECT_NAME)", p_objects)
        self.rule("W01", "CENTER_NAME written as GMAT writes it ('Earth')",
                  OEMSEG + " GetMetaDataForWriting (1.0: centerName as is), " + PROP + " BuildCoordinates",
                  w_center, warn=True)
        self.nsegs, self.ndata = len(segs), sum(len(s.data) for s in segs)

    def report(self):
        nfail = 0
        print("== %s" % self.path)
        for status, rid, title, source, problems in self.results:
            nfail += status == "FAIL"
            print("%s %s %s [%s]%s" % (status, rid, title, source, " -- %d issue(s)" % len(problems) if problems else ""))
            for p in problems[:MAX_QUOTES]:
                print("      %s" % p)
            if len(problems) > MAX_QUOTES:
                print("      ... and %d more" % (len(problems) - MAX_QUOTES))
        print("   %d segment(s), %d data line(s); %s" % (self.nsegs, self.ndata,
                                                         "OK" if nfail == 0 else "%d rule(s) violated" % nfail))
        return nfail


def main(argv):
    if len(argv) < 2:
        print("Usage: oem_gmat_rules.py FILE...", file=sys.stderr)
        return 2
    total = 0
    for path in argv[1:]:
        c = Checker(path)
        c.run()
        total += c.report()
    return 1 if total else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
