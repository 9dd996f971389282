#!/usr/bin/env python3
"""Check CCSDS OEM (KVN) files against the rules of Orekit's OEM reader.

Usage: oem_rules.py FILE...

Orekit cannot be run here, so its reader's rules were read from its source
(repository CS-SI/Orekit, Orekit 11-13, package org.orekit.files.ccsds) and are
re-stated below, each with the source file it comes from.  Paths are abbreviated:
  ccsds/ = src/main/java/org/orekit/files/ccsds/
  time/  = src/main/java/org/orekit/time/
  utils/ = src/main/java/org/orekit/utils/
  general/ = src/main/java/org/orekit/files/general/

Each rule prints one line per file: PASS, FAIL (a violation: Orekit throws, or
would build a wrong or unusable ephemeris) or WARN (not an Orekit error, but worth
knowing; WARN does not change the exit status).  The first few offending lines
are quoted.  Exit status: 0 if no FAIL in any file, 1 otherwise, 2 on usage error.

Only the standard library is used.
"""

import math
import re
import sys
from decimal import Decimal

MAX_QUOTES = 3

# --------------------------------------------------------------------------
# Lexer: the same line classes as ccsds/utils/lexical/KvnLexicalAnalyzer.java
# (blank lines skipped; otherwise key = value [units], COMMENT, XXX_START,
# XXX_STOP, or a raw data line).  Keys must be upper case.
# --------------------------------------------------------------------------
BLANK = r"[ \t]"
RE_KV = re.compile(r"^" + BLANK + r"*([A-Z][A-Z_0-9]*)" + BLANK + r"*=" + BLANK
                   + r"*([!-~].*?)(?:" + BLANK + r"+\[([^\]]*)\])?" + BLANK + r"*$")
RE_COMMENT = re.compile(r"^" + BLANK + r"*(COMMENT)" + BLANK + r"*((?:[!-~].*?)?)" + BLANK + r"*$")
RE_START = re.compile(r"^" + BLANK + r"*([A-Z][A-Z_0-9]*)_START" + BLANK + r"*$")
RE_STOP = re.compile(r"^" + BLANK + r"*([A-Z][A-Z_0-9]*)_STOP" + BLANK + r"*$")


class Tok:
    __slots__ = ("kind", "name", "value", "units", "line", "text")

    def __init__(self, kind, name, value, units, line, text):
        self.kind, self.name, self.value, self.units, self.line, self.text = kind, name, value, units, line, text


def lex(lines):
    toks = []
    for n, raw in enumerate(lines, 1):
        if raw.strip() == "":
            continue  # KvnLexicalAnalyzer: blank lines are skipped anywhere
        m = RE_KV.match(raw)
        if m:
            toks.append(Tok("ENTRY", m.group(1), m.group(2), m.group(3), n, raw))
            continue
        m = RE_COMMENT.match(raw)
        if m:
            toks.append(Tok("ENTRY", "COMMENT", m.group(2), None, n, raw))
            continue
        m = RE_START.match(raw)
        if m:
            toks.append(Tok("START", m.group(1), None, None, n, raw))
            continue
        m = RE_STOP.match(raw)
        if m:
            toks.append(Tok("STOP", m.group(1), None, None, n, raw))
            continue
        toks.append(Tok("RAW", None, raw, None, n, raw))
    return toks


# --------------------------------------------------------------------------
# Dates: time/DateComponents.java (CALENDAR_FORMAT, ORDINAL_FORMAT, WEEK_FORMAT),
# time/TimeComponents.java (ISO8601_FORMATS), time/DateTimeComponents.parseDateTime
# ('T' separator), ccsds/definitions/TimeConverter.java (no 'T' = relative date,
# only if a mission reference date is set, which the default ParserBuilder leaves null).
# --------------------------------------------------------------------------
RE_CAL = re.compile(r"^(-?\d\d\d\d)-?(\d\d)-?(\d\d)$")
RE_ORD = re.compile(r"^(-?\d\d\d\d)-?(\d\d\d)$")
RE_WEEK = re.compile(r"^(-?\d\d\d\d)-?W(\d\d)-?(\d)$")
RE_TIME = re.compile(r"^(\d\d):?(\d\d):?(\d\d(?:[.,]\d+)?)?(?:Z|([-+]\d\d(?::?\d\d)?))?$")
MDAYS = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31]


def leap(y):
    return (y % 4 == 0 and y % 100 != 0) or y % 400 == 0


def days_from_civil(y, m, d):
    y -= m <= 2
    era = (y if y >= 0 else y - 399) // 400
    yoe = y - era * 400
    doy = (153 * (m + (-3 if m > 2 else 9)) + 2) // 5 + d - 1
    doe = yoe * 365 + yoe // 4 - yoe // 100 + doy
    return era * 146097 + doe - 719468


def parse_date(s):
    """Return (seconds since 1970 as Decimal, None) or (None, reason)."""
    t = s.find("T")
    if t <= 0:
        return None, "no 'T' (Orekit would read it as a relative date, which needs a mission reference date)"
    dpart, tpart = s[:t], s[t + 1:]
    m = RE_CAL.match(dpart)
    if m:
        y, mo, d = int(m.group(1)), int(m.group(2)), int(m.group(3))
        if not (1 <= mo <= 12) or not (1 <= d <= MDAYS[mo - 1] + (1 if mo == 2 and leap(y) else 0)):
            return None, "non-existent calendar date"
        days = days_from_civil(y, mo, d)
    else:
        m = RE_ORD.match(dpart)
        if m:
            y, doy = int(m.group(1)), int(m.group(2))
            if not (1 <= doy <= (366 if leap(y) else 365)):
                return None, "non-existent day of year"
            days = days_from_civil(y, 1, 1) + doy - 1
        elif RE_WEEK.match(dpart):
            return None, "week dates are legal for Orekit but not checked by this script"
        else:
            return None, "date part does not match YYYY-MM-DD or YYYY-DDD"
    m = RE_TIME.match(tpart)
    if not m:
        return None, "time part does not match hh:mm:ss[.fff][Z|+hh:mm]"
    h, mi = int(m.group(1)), int(m.group(2))
    sec = Decimal(m.group(3).replace(",", ".")) if m.group(3) else Decimal(0)
    if h > 23 or mi > 59:
        return None, "hour or minute out of range"
    if sec >= 60:
        # TimeComponents accepts up to 62 s, but in UTC a 60th second exists only
        # during a leap second; a writer that never meant one should not print it.
        return None, "seconds >= 60 (only valid inside a UTC leap second)"
    off = 0
    if m.group(4):
        z = m.group(4).replace(":", "")
        sign = -1 if z[0] == "-" else 1
        off = sign * (int(z[1:3]) * 60 + (int(z[3:5]) if len(z) > 3 else 0))
    return Decimal(days) * 86400 + h * 3600 + mi * 60 + sec - off * 60, None


# Java Double.parseDouble grammar (decimal floating point, optional exponent,
# optional d/f suffix, NaN / Infinity); used by OemParser.processKvnDataToken.
RE_JAVA_DOUBLE = re.compile(r"^[+-]?(NaN|Infinity|((\d+\.?\d*|\.\d+)([eE][+-]?\d+)?)[fFdD]?)$")
RE_JAVA_INT = re.compile(r"^[+-]?\d+$")

# ccsds/definitions/TimeSystem.java
TIME_SYSTEMS = {"GMST", "GPS", "MET", "MRT", "SCLK", "TAI", "TCB", "TDB", "TCG", "TT", "UT1", "UTC"}
NEEDS_REFERENCE = {"MET", "MRT", "SCLK"}
# ccsds/definitions/CelestialBodyFrame.java
FRAMES = {"EME2000", "J2000", "GCRF", "GRC", "GTOD", "ICRF", "ITRF", "ITRF2020", "ITRF2014", "ITRF2008",
          "ITRF2005", "ITRF2000", "ITRF1997", "ITRF1996", "ITRF1994", "ITRF1993", "ITRF1992", "ITRF1991",
          "ITRF1990", "ITRF1989", "ITRF1988", "MCI", "TDR", "TEME", "TOD"}
# ccsds/definitions/CenterName.java (+ aliases in ccsds/utils/lexical/ParseToken.body())
CENTERS = {"SOLAR_SYSTEM_BARYCENTER", "SUN", "MERCURY", "VENUS", "EARTH_MOON", "EARTH", "MOON", "MARS",
           "JUPITER", "SATURN", "URANUS", "NEPTUNE", "PLUTO"}
CENTER_ALIASES = {"SOLAR SYSTEM BARYCENTER": "SOLAR_SYSTEM_BARYCENTER", "SSB": "SOLAR_SYSTEM_BARYCENTER",
                  "EARTH MOON BARYCENTER": "EARTH_MOON", "EARTH-MOON BARYCENTER": "EARTH_MOON",
                  "EARTH BARYCENTER": "EARTH_MOON", "EMB": "EARTH_MOON"}
# ccsds/ndm/odm/oem/InterpolationMethod.java
INTERPOLATIONS = {"HERMITE", "LAGRANGE", "LINEAR", "PROPAGATE"}
# ccsds/section/HeaderKey.java (+ CLASSIFICATION in Header.java of Orekit 13)
HEADER_KEYS = {"COMMENT", "CREATION_DATE", "ORIGINATOR", "MESSAGE_ID", "CLASSIFICATION"}
# ccsds/section/MetadataKey.java, ccsds/ndm/odm/OdmMetadataKey.java,
# ccsds/ndm/odm/CommonMetadataKey.java, ccsds/ndm/odm/oem/OemMetadataKey.java
META_KEYS = {"COMMENT", "TIME_SYSTEM", "OBJECT_NAME", "OBJECT_ID", "CENTER_NAME", "REF_FRAME",
             "REF_FRAME_EPOCH", "START_TIME", "STOP_TIME", "USEABLE_START_TIME", "USEABLE_STOP_TIME",
             "INTERPOLATION", "INTERPOLATION_DEGREE"}
META_REQUIRED = ["OBJECT_NAME", "OBJECT_ID", "CENTER_NAME", "REF_FRAME", "TIME_SYSTEM", "START_TIME", "STOP_TIME"]
META_DATES = ["START_TIME", "STOP_TIME", "USEABLE_START_TIME", "USEABLE_STOP_TIME"]
# ccsds/ndm/ParserBuilder.java: default interpolation degree 1
DEFAULT_DEGREE = 1


def normalized(v):
    """ParseToken.getContentAsNormalizedString: '_' -> ' ', blanks collapsed."""
    return re.sub(r"\s+", " ", v.replace("_", " ")).strip()


MU_EARTH = 398600.4418      # km^3/s^2
J2_EARTH = 1.08262668e-3
RE_EARTH = 6378.137         # km


def accel(r):
    """Two-body + J2 acceleration (km/s^2), pole along z (good enough for EME2000/GCRF)."""
    x, y, z = r
    rn2 = x * x + y * y + z * z
    rn = math.sqrt(rn2)
    k = -MU_EARTH / (rn2 * rn)
    f = 1.5 * J2_EARTH * MU_EARTH * RE_EARTH ** 2 / rn ** 5
    zz = 5.0 * z * z / rn2
    return (k * x + f * x * (zz - 1.0), k * y + f * y * (zz - 1.0), k * z + f * z * (zz - 3.0))


def velocity_jumps(where, epochs):
    """Heuristic: for smooth motion r1 - r0 - (v0 + v1) dt / 2 + (a1 - a0) dt^2 / 12 = O(dt^5).
    Its size, scaled by dt^5, is nearly constant along an orbit; a pair whose residual is far
    above that (and above 0.1 m) straddles an impulse: the velocity at one end is not the
    derivative of the positions, and Orekit's Hermite interpolation will bend the path there."""
    pts = []
    for t, tok in epochs:
        f = tok.text.split()
        try:
            pts.append((float(t), [float(v) for v in f[1:4]], [float(v) for v in f[4:7]], tok))
        except ValueError:
            return []
    res = []
    for (t0, r0, v0, k0), (t1, r1, v1, k1) in zip(pts, pts[1:]):
        dt = t1 - t0
        if dt <= 0:
            continue
        a0, a1 = accel(r0), accel(r1)
        e = math.sqrt(sum((r1[i] - r0[i] - 0.5 * (v0[i] + v1[i]) * dt + (a1[i] - a0[i]) * dt * dt / 12.0) ** 2
                          for i in range(3))) * 1e3  # m
        res.append((e, dt, k0, k1))
    if len(res) < 5:
        return []
    scaled = sorted(e / (dt / 100.0) ** 5 for e, dt, _, _ in res)
    med = scaled[len(scaled) // 2]
    out = []
    for e, dt, k0, k1 in res:
        expected = med * (dt / 100.0) ** 5
        if e > 0.1 and e > 20.0 * expected:
            out.append("%s: lines %d-%d (%s .. %s): position/velocity mismatch %.3f m, smooth motion gives "
                       "~%.3g m: a velocity jump inside the segment" % (
                           where, k0.line, k1.line, k0.text.split()[0], k1.text.split()[0], e, expected))
    return out


class Segment:
    def __init__(self, start_line):
        self.start_line = start_line
        self.meta = {}          # key -> (value, line)
        self.meta_order = []    # (key, line)
        self.data = []          # (epoch Decimal or None, tok)
        self.data_comments = []  # (line, before_first_data)


class Checker:
    def __init__(self, path):
        self.path = path
        self.results = []  # (status, rule_id, title, source, detail list)

    def rule(self, rid, title, source, problems, warn=False):
        status = "PASS" if not problems else ("WARN" if warn else "FAIL")
        self.results.append((status, rid, title, source, problems))

    # ------------------------------------------------------------------
    def run(self):
        try:
            with open(self.path, "r", encoding="utf-8", newline="") as f:
                text = f.read()
        except (OSError, UnicodeDecodeError) as e:
            self.rule("R00", "file is readable UTF-8 text", "ccsds/utils/lexical/KvnLexicalAnalyzer.java",
                      ["%s" % e])
            return
        lines = text.splitlines()
        toks = lex(lines)
        self.check_structure(toks)
        self.check_header()
        self.check_segments()
        self.check_file_level(lines)

    # ------------------------------------------------------------------
    def check_structure(self, toks):
        """State machine of OemParser + HeaderProcessingState + KvnStructureKey + ErrorState."""
        p_first, p_empty, p_struct, p_hkeys, p_hcomm, p_mkeys, p_mcomm, p_dcomm = ([] for _ in range(8))
        p_tsorder, p_fields, p_numbers, p_units = [], [], [], []
        self.version = None
        self.header = {}
        self.segments = []
        state = "VERSION"
        header_content = False
        seg = None
        meta_content = False
        for t in toks:
            # AbstractMessageParser.process: empty value forbidden for non-COMMENT keys.
            # (With the lexer's VALUE pattern an empty value does not even lex as key=value,
            # it becomes a raw line; either way Orekit refuses it.)
            if t.kind == "RAW" and re.match(r"^\s*[A-Z][A-Z_0-9]*\s*=\s*$", t.text):
                p_empty.append("line %d: %r" % (t.line, t.text))
                continue
            if state == "VERSION":
                if t.kind == "ENTRY" and t.name == "CCSDS_OEM_VERS":
                    if not RE_JAVA_DOUBLE.match(t.value) or t.value.lstrip("+-") in ("NaN", "Infinity"):
                        p_first.append("line %d: version %r is not a number" % (t.line, t.value))
                    else:
                        self.version = (float(t.value.rstrip("fFdD")), t.value, t.line)
                else:
                    p_first.append("line %d: first non-blank line is not CCSDS_OEM_VERS = ...: %r"
                                   % (t.line, t.text))
                state = "HEADER"
                continue
            if state == "HEADER":
                if t.kind == "ENTRY" and t.name in HEADER_KEYS:
                    if t.name == "COMMENT":
                        if header_content:
                            p_hcomm.append("line %d: header COMMENT after CREATION_DATE/ORIGINATOR" % t.line)
                    else:
                        header_content = True
                        self.header[t.name] = (t.value, t.line)
                    continue
                if t.kind == "START" and t.name == "META":
                    state = "META"
                    seg = Segment(t.line)
                    self.segments.append(seg)
                    meta_content = False
                    continue
                if t.kind == "RAW":
                    p_struct.append("line %d: data line before any META_START: %r" % (t.line, t.text))
                else:
                    p_hkeys.append("line %d: %s is not a header key (CCSDS_UNEXPECTED_KEYWORD)" % (t.line, t.name))
                continue
            if state == "META":
                if t.kind == "STOP" and t.name == "META":
                    state = "DATA"
                    continue
                if t.kind == "ENTRY" and t.name in META_KEYS:
                    if t.name == "COMMENT":
                        if meta_content:
                            p_mcomm.append("line %d: metadata COMMENT after another metadata key" % t.line)
                        continue
                    meta_content = True
                    if t.name in META_DATES and "TIME_SYSTEM" not in seg.meta:
                        p_tsorder.append("line %d: %s before TIME_SYSTEM (CCSDS_TIME_SYSTEM_NOT_READ_YET)"
                                         % (t.line, t.name))
                    seg.meta[t.name] = (t.value, t.line)
                    seg.meta_order.append((t.name, t.line))
                    if t.units is not None:
                        p_units.append("line %d: value of %s ends with ' [%s]', which Orekit's lexer takes as units"
                                       " and strips from the value" % (t.line, t.name, t.units))
                    continue
                if t.kind == "RAW":
                    p_struct.append("line %d: data line inside META_START/META_STOP: %r" % (t.line, t.text))
                else:
                    p_mkeys.append("line %d: %s is not an OEM metadata key (CCSDS_UNEXPECTED_KEYWORD)"
                                   % (t.line, t.name or t.text))
                continue
            if state == "DATA":
                if t.kind == "START" and t.name == "META":
                    state = "META"
                    seg = Segment(t.line)
                    self.segments.append(seg)
                    meta_content = False
                    continue
                if t.kind == "START" and t.name == "COVARIANCE":
                    state = "COV"
                    continue
                if t.kind == "ENTRY" and t.name == "COMMENT":
                    if seg.data:
                        p_dcomm.append("line %d: COMMENT between data lines" % t.line)
                    continue
                if t.kind == "RAW":
                    fields = t.text.split()
                    if len(fields) not in (7, 10):
                        p_fields.append("line %d: %d fields (need 7 or 10): %r" % (t.line, len(fields), t.text))
                        continue
                    bad = [f for f in fields[1:] if not RE_JAVA_DOUBLE.match(f)]
                    nonfinite = [f for f in fields[1:] if RE_JAVA_DOUBLE.match(f) and
                                 not math.isfinite(float(f.rstrip("fFdD")))]
                    if bad or nonfinite:
                        p_numbers.append("line %d: not a finite Java double: %s" % (t.line, " ".join(bad + nonfinite)))
                    seg.data.append((t, fields))
                    continue
                p_struct.append("line %d: unexpected %s %s in data section" % (t.line, t.kind, t.name))
                continue
            if state == "COV":
                if t.kind == "STOP" and t.name == "COVARIANCE":
                    state = "DATA"
                continue  # covariance content is not produced by massx; not checked
        if state == "VERSION":
            p_first.append("file is empty")
        if state in ("HEADER",) and not self.segments:
            p_struct.append("no META_START: no segment at all")
        if state == "META":
            p_struct.append("file ends inside a metadata block (no META_STOP)")
        if state == "COV":
            p_struct.append("file ends inside a covariance block (no COVARIANCE_STOP)")

        self.rule("R01", "first non-blank line is CCSDS_OEM_VERS = <number>",
                  "ccsds/section/HeaderProcessingState.java (UNSUPPORTED_FILE_FORMAT otherwise)", p_first)
        self.rule("R02", "no key with an empty value",
                  "ccsds/utils/parsing/AbstractMessageParser.java (UNINITIALIZED_VALUE_FOR_KEY)", p_empty)
        self.rule("R03", "header holds only COMMENT, CREATION_DATE, ORIGINATOR, MESSAGE_ID, CLASSIFICATION",
                  "ccsds/section/HeaderKey.java + ccsds/utils/parsing/ErrorState.java", p_hkeys)
        self.rule("R04", "block structure: header, then (META_START keys META_STOP data lines)+",
                  "ccsds/section/KvnStructureKey.java, ccsds/ndm/odm/oem/OemParser.java, "
                  "ccsds/utils/parsing/ErrorState.java", p_struct)
        self.rule("R05", "metadata keys are OEM metadata keys",
                  "ccsds/ndm/odm/oem/OemParser.java processMetadataToken: MetadataKey, OdmMetadataKey, "
                  "CommonMetadataKey, OemMetadataKey", p_mkeys)
        self.rule("R06", "COMMENT only at the start of header / metadata / data",
                  "ccsds/section/CommentsContainer.java (refuseFurtherComments); data part: CCSDS rule, "
                  "OemData.addData does not refuse comments", p_hcomm + p_mcomm + p_dcomm)
        self.rule("R07", "TIME_SYSTEM comes before START_TIME/STOP_TIME/USEABLE_*",
                  "ccsds/utils/lexical/ParseToken.java processAsDate (CCSDS_TIME_SYSTEM_NOT_READ_YET)", p_tsorder)
        self.rule("R08", "data lines have 7 or 10 blank-separated fields",
                  "ccsds/ndm/odm/oem/OemParser.java processKvnDataToken (UNABLE_TO_PARSE_LINE_IN_FILE)", p_fields)
        self.rule("R09", "data values are finite numbers Java's Double.parseDouble reads",
                  "ccsds/ndm/odm/oem/OemParser.java processKvnDataToken (NumberFormatException)", p_numbers)
        self.rule("R10", "no metadata value ends with ' [..]' (taken as units by the lexer)",
                  "ccsds/utils/lexical/KvnLexicalAnalyzer.java (UNITS group)", p_units)

    # ------------------------------------------------------------------
    def check_header(self):
        p_req, p_date, p_ver = [], [], []
        for k in ("CREATION_DATE", "ORIGINATOR"):
            if k not in self.header:
                p_req.append("%s missing (UNINITIALIZED_VALUE_FOR_KEY)" % k)
        if "CREATION_DATE" in self.header:
            v, n = self.header["CREATION_DATE"]
            _, why = parse_date(v)
            if why:
                p_date.append("line %d: CREATION_DATE %r: %s" % (n, v, why))
        if self.version is not None:
            ver, text, n = self.version
            for k in ("MESSAGE_ID", "CLASSIFICATION"):
                if k in self.header and ver < 3.0:
                    p_ver.append("line %d: %s is only allowed from version 3.0, file says %s"
                                 % (self.header[k][1], k, text))
        self.rule("R11", "header has CREATION_DATE and ORIGINATOR",
                  "ccsds/section/Header.java validate", p_req)
        self.rule("R12", "CREATION_DATE is an ISO-8601 UTC date Orekit parses",
                  "ccsds/section/HeaderProcessingState.java (UTC) + time/DateTimeComponents.java", p_date)
        self.rule("R13", "MESSAGE_ID / CLASSIFICATION only with CCSDS_OEM_VERS >= 3.0",
                  "ccsds/section/Header.java checkAllowed + ccsds/ndm/odm/OdmHeader.java (3.0)", p_ver)
        # GMAT, for information (not Orekit): nasa/GMAT CCSDSOEMReader.cpp IsValidVersion
        gm = []
        if self.version is not None:
            _, text, n = self.version
            if text == "2.0":
                gm.append("line %d: GMAT reads CCSDS_OEM_VERS = 2.0 only in its TESTING run mode "
                          "(otherwise it throws); it accepts 1.0" % n)
            elif text != "1.0":
                gm.append("line %d: GMAT accepts only 1.0 (and 2.0 in TESTING mode), not %r" % (n, text))
        for k in ("MESSAGE_ID", "CLASSIFICATION"):
            if k in self.header:
                gm.append("line %d: GMAT refuses header key %s" % (self.header[k][1], k))
        self.rule("G01", "[GMAT, not Orekit] version and header keys GMAT's reader accepts",
                  "nasa/GMAT CCSDSOEMReader.cpp (IsValidVersion, ParseFile)", gm, warn=True)

    # ------------------------------------------------------------------
    def check_segments(self):
        p_req, p_ts, p_tsame, p_frame, p_center, p_dates, p_interp = [], [], [], [], [], [], []
        p_epoch_fmt, p_order, p_span, p_points, p_units, p_sat, p_ids = [], [], [], [], [], [], []
        w_norm, w_jump = [], []
        time_systems = []
        by_id = {}
        names_by_id = {}
        for i, s in enumerate(self.segments, 1):
            where = "segment %d (META_START line %d)" % (i, s.start_line)
            for k in META_REQUIRED:
                if k not in s.meta:
                    p_req.append("%s: %s missing (UNINITIALIZED_VALUE_FOR_KEY)" % (where, k))
            ts = s.meta.get("TIME_SYSTEM", (None, None))[0]
            if ts is not None:
                tsu = normalized(ts).upper()
                if tsu not in TIME_SYSTEMS:
                    p_ts.append("%s line %d: TIME_SYSTEM %r unknown (CCSDS_TIME_SYSTEM_NOT_IMPLEMENTED)"
                                % (where, s.meta["TIME_SYSTEM"][1], ts))
                elif tsu in NEEDS_REFERENCE:
                    p_ts.append("%s: TIME_SYSTEM %s needs a mission reference date given to the parser" % (where, tsu))
                time_systems.append((tsu, where))
            if "REF_FRAME" in s.meta:
                v, n = s.meta["REF_FRAME"]
                f = normalized(v).upper().replace("-", "").replace(" ", "_")
                m = re.match(r"^ITRF(\d\d)$", f)
                if m and 87 < int(m.group(1)) < 100:
                    f = "ITRF19" + m.group(1)
                if f not in FRAMES:
                    p_frame.append("%s line %d: REF_FRAME %r is not a CelestialBodyFrame (getFrame throws "
                                   "CCSDS_INVALID_FRAME)" % (where, n, v))
            if "CENTER_NAME" in s.meta:
                v, n = s.meta["CENTER_NAME"]
                c = normalized(v).upper()
                c = CENTER_ALIASES.get(c, c)
                if c not in CENTERS:
                    p_center.append("%s line %d: CENTER_NAME %r has no Orekit body (getFrame throws "
                                    "NO_DATA_LOADED_FOR_CELESTIAL_BODY)" % (where, n, v))
            when = {}
            for k in META_DATES:
                if k in s.meta:
                    v, n = s.meta[k]
                    t, why = parse_date(v)
                    if why:
                        p_dates.append("%s line %d: %s %r: %s" % (where, n, k, v, why))
                    else:
                        when[k] = t
            if "START_TIME" in when and "STOP_TIME" in when and when["START_TIME"] > when["STOP_TIME"]:
                p_dates.append("%s: START_TIME after STOP_TIME" % where)
            degree = DEFAULT_DEGREE
            if "INTERPOLATION" in s.meta:
                v, n = s.meta["INTERPOLATION"]
                if normalized(v).upper() not in INTERPOLATIONS:
                    p_interp.append("%s line %d: INTERPOLATION %r not in %s" % (where, n, v, sorted(INTERPOLATIONS)))
            if "INTERPOLATION_DEGREE" in s.meta:
                v, n = s.meta["INTERPOLATION_DEGREE"]
                if not RE_JAVA_INT.match(v):
                    p_interp.append("%s line %d: INTERPOLATION_DEGREE %r is not an integer" % (where, n, v))
                else:
                    degree = int(v)
                    if degree < 0:
                        p_interp.append("%s line %d: INTERPOLATION_DEGREE %d < 0 (SortedListTrimmer needs >= 1 "
                                        "point)" % (where, n, degree))
            for k in ("OBJECT_NAME", "OBJECT_ID"):
                if k in s.meta and "_" in s.meta[k][0]:
                    w_norm.append("%s line %d: '_' in %s %r is read as a space" % (where, s.meta[k][1], k, s.meta[k][0]))

            # epochs
            epochs = []
            for tok, fields in s.data:
                t, why = parse_date(fields[0])
                if why:
                    if len(p_epoch_fmt) < 50:
                        p_epoch_fmt.append("line %d: epoch %r: %s" % (tok.line, fields[0], why))
                    continue
                epochs.append((t, tok))
                if s.meta.get("CENTER_NAME", ("",))[0].strip().upper() == "EARTH":
                    try:
                        r = math.sqrt(sum(float(x) ** 2 for x in fields[1:4]))
                        v = math.sqrt(sum(float(x) ** 2 for x in fields[4:7]))
                        if not (6000.0 <= r <= 1.0e7) or not (v < 20.0):
                            if len(p_units) < 50:
                                p_units.append("line %d: |r| = %.6g km, |v| = %.6g km/s: not km and km/s about "
                                               "the Earth" % (tok.line, r, v))
                    except ValueError:
                        pass
            if s.meta.get("CENTER_NAME", ("",))[0].strip().upper() == "EARTH":
                w_jump.extend(velocity_jumps(where, epochs))
            for (t0, k0), (t1, k1) in zip(epochs, epochs[1:]):
                if t1 <= t0:
                    p_order.append("%s: line %d epoch %s %s line %d epoch %s" % (
                        where, k1.line, k1.text.split()[0], "duplicates" if t1 == t0 else "precedes",
                        k0.line, k0.text.split()[0]))
            if epochs and "START_TIME" in when and "STOP_TIME" in when:
                first, last = epochs[0][0], epochs[-1][0]
                lo = min(e for e, _ in epochs)
                hi = max(e for e, _ in epochs)
                use_lo = when.get("USEABLE_START_TIME", when["START_TIME"])
                use_hi = when.get("USEABLE_STOP_TIME", when["STOP_TIME"])
                if lo < when["START_TIME"] or hi > when["STOP_TIME"]:
                    p_span.append("%s: data epochs [%s .. %s] leave [START_TIME, STOP_TIME]" % (
                        where, epochs[0][1].text.split()[0], epochs[-1][1].text.split()[0]))
                if use_lo < first or use_hi > last:
                    p_span.append("%s: propagator span [%s .. %s] (USEABLE_* or START/STOP) is not covered "
                                  "by the data [%s .. %s]: interpolation at its ends throws" % (
                                      where,
                                      s.meta.get("USEABLE_START_TIME", s.meta.get("START_TIME"))[0],
                                      s.meta.get("USEABLE_STOP_TIME", s.meta.get("STOP_TIME"))[0],
                                      epochs[0][1].text.split()[0], epochs[-1][1].text.split()[0]))
            need = max(degree + 1, 1)
            if len(s.data) < need:
                p_points.append("%s: %d data line(s), interpolation degree %d needs at least %d "
                                "(NOT_ENOUGH_DATA; 0 lines also breaks the propagator's constructor)"
                                % (where, len(s.data), degree, need))
            if "OBJECT_ID" in s.meta:
                oid = normalized(s.meta["OBJECT_ID"][0])
                by_id.setdefault(oid, []).append((i, when, where))
                names_by_id.setdefault(oid, set()).add(normalized(s.meta.get("OBJECT_NAME", ("",))[0]).upper())

        if time_systems:
            ref = time_systems[0][0]
            for tsu, where in time_systems[1:]:
                if tsu != ref:
                    p_tsame.append("%s: TIME_SYSTEM %s differs from the first segment's %s "
                                   "(CCSDS_INCONSISTENT_TIME_SYSTEMS)" % (where, tsu, ref))
        for oid, segs in by_id.items():
            if len(names_by_id[oid]) > 1:
                p_ids.append("OBJECT_ID %r is shared by OBJECT_NAMEs %s: Orekit merges them into one satellite"
                             % (oid, sorted(names_by_id[oid])))
            if len(segs) > 1:
                spans = []
                for i, when, where in segs:
                    lo = when.get("USEABLE_START_TIME", when.get("START_TIME"))
                    hi = when.get("USEABLE_STOP_TIME", when.get("STOP_TIME"))
                    spans.append((lo, hi, where))
                starts = [s[0] for s in spans]
                if len(set(starts)) != len(starts):
                    p_sat.append("OBJECT_ID %r: several segments share a start time; AggregateBoundedPropagator "
                                 "keeps only one of them" % oid)
                for a, b in zip(spans, spans[1:]):
                    if a[0] is not None and b[0] is not None and b[0] < a[0]:
                        p_sat.append("OBJECT_ID %r: %s starts before the earlier-listed %s; OemSatelliteEphemeris "
                                     "takes getStart from the first listed segment and getStop from the last"
                                     % (oid, b[2], a[2]))
                ordered = sorted(spans, key=lambda s: (s[0] is None, s[0]))
                for a, b in zip(ordered, ordered[1:]):
                    if a[1] is not None and b[0] is not None and b[0] < a[1]:
                        p_sat.append("OBJECT_ID %r: %s overlaps %s (the later start wins)" % (oid, b[2], a[2]))

        self.rule("R14", "each segment has OBJECT_NAME, OBJECT_ID, CENTER_NAME, REF_FRAME, TIME_SYSTEM, "
                  "START_TIME, STOP_TIME",
                  "ccsds/ndm/odm/OdmCommonMetadata.java, ccsds/section/Metadata.java, "
                  "ccsds/ndm/odm/oem/OemMetadata.java validate", p_req)
        self.rule("R15", "TIME_SYSTEM is a CCSDS time system Orekit implements (no reference date needed)",
                  "ccsds/definitions/TimeSystem.java parse", p_ts)
        self.rule("R16", "all segments use the same TIME_SYSTEM",
                  "ccsds/ndm/odm/oem/Oem.java checkTimeSystems", p_tsame)
        self.rule("R17", "REF_FRAME is a celestial-body frame (EME2000, GCRF, ITRF..., TOD, ...)",
                  "ccsds/definitions/CelestialBodyFrame.java, FrameFacade.java, ccsds/ndm/odm/CommonMetadataKey.java "
                  "(allowCelestial only)", p_frame)
        self.rule("R18", "CENTER_NAME names a body Orekit knows",
                  "ccsds/definitions/CenterName.java, ccsds/utils/lexical/ParseToken.java processAsCenter, "
                  "ccsds/ndm/odm/OdmCommonMetadata.java getFrame", p_center)
        self.rule("R19", "START/STOP/USEABLE_* times parse (YYYY-MM-DDThh:mm:ss[.f...][Z]) and START <= STOP",
                  "time/DateComponents.java, time/TimeComponents.java, ccsds/definitions/TimeConverter.java",
                  p_dates)
        self.rule("R20", "INTERPOLATION in {HERMITE, LAGRANGE, LINEAR, PROPAGATE}, INTERPOLATION_DEGREE integer",
                  "ccsds/ndm/odm/oem/OemMetadataKey.java, InterpolationMethod.java", p_interp)
        self.rule("R21", "data epochs parse as dates in the segment's time system",
                  "ccsds/ndm/odm/oem/OemParser.java processKvnDataToken + time/TimeComponents.java", p_epoch_fmt)
        self.rule("R22", "positions in km and velocities in km/s (plausible Earth-orbit magnitudes)",
                  "ccsds/ndm/odm/oem/OemParser.java (Unit.KILOMETRE, Units.KM_PER_S; no unit field in the line)",
                  p_units)
        self.rule("R23", "epochs strictly increasing within a segment (no duplicates)",
                  "utils/SortedListTrimmer.java (list must be sorted), general/EphemerisSegmentPropagator.java "
                  "(Hermite: duplicated abscissa)", p_order)
        self.rule("R24", "data epochs inside [START_TIME, STOP_TIME] and the usable span covered by data",
                  "ccsds/ndm/odm/oem/OemSegment.java getStart/getStop + utils/SortedListTrimmer.java "
                  "(UNABLE_TO_GENERATE_NEW_DATA_BEFORE/AFTER)", p_span)
        self.rule("R25", "each segment has >= INTERPOLATION_DEGREE + 1 points (default degree 1: 2 points)",
                  "ccsds/ndm/odm/oem/OemSegment.java getInterpolationSamples, ccsds/ndm/ParserBuilder.java, "
                  "utils/SortedListTrimmer.java (NOT_ENOUGH_DATA)", p_points)
        self.rule("R26", "one OBJECT_ID per object; its segments listed in time order, distinct starts, no overlap",
                  "ccsds/ndm/odm/oem/Oem.java getSatellites, OemSatelliteEphemeris.java, "
                  "src/main/java/org/orekit/propagation/analytical/AggregateBoundedPropagator.java",
                  p_ids + p_sat)
        self.rule("W04", "[interpolation quality, not a parse error] no velocity jump (impulse) inside a segment",
                  "general/EphemerisFile.java (segments split at discontinuities such as maneuvers); "
                  "general/EphemerisSegmentPropagator.java (Hermite across the whole segment)", w_jump, warn=True)
        self.rule("W01", "no '_' in OBJECT_NAME / OBJECT_ID (read back as a space)",
                  "ccsds/utils/lexical/ParseToken.java getContentAsNormalizedString", w_norm, warn=True)

    # ------------------------------------------------------------------
    def check_file_level(self, lines):
        long_lines = ["line %d: %d characters" % (n, len(l)) for n, l in enumerate(lines, 1) if len(l) > 254]
        self.rule("W02", "[CCSDS, not Orekit] KVN lines at most 254 characters",
                  "CCSDS 502.0-B-2 KVN line length (Orekit's BufferedReader has no limit)", long_lines, warn=True)
        nonascii = ["line %d" % n for n, l in enumerate(lines, 1) if any(ord(c) > 126 for c in l)]
        self.rule("W03", "[CCSDS, not Orekit] ASCII text only",
                  "CCSDS 502.0-B-2 (Orekit reads UTF-8)", nonascii[:MAX_QUOTES], warn=True)

    # ------------------------------------------------------------------
    def report(self):
        nfail = 0
        print("== %s" % self.path)
        for status, rid, title, source, problems in self.results:
            if status == "FAIL":
                nfail += 1
            extra = "" if not problems else " -- %d issue(s)" % len(problems)
            print("%s %s %s [%s]%s" % (status, rid, title, source, extra))
            for p in problems[:MAX_QUOTES]:
                print("      %s" % p)
            if len(problems) > MAX_QUOTES:
                print("      ... and %d more" % (len(problems) - MAX_QUOTES))
        segs = getattr(self, "segments", [])
        print("   %d segment(s), %d data line(s); %s" % (
            len(segs), sum(len(s.data) for s in segs), "OK" if nfail == 0 else "%d rule(s) violated" % nfail))
        return nfail


def main(argv):
    if len(argv) < 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    total = 0
    for path in argv[1:]:
        c = Checker(path)
        c.run()
        total += c.report()
    return 1 if total else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
