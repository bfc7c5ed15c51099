"""The input sections of a run's report: the vehicle (with the label and comment of every value from its file), the
aerodynamic coefficients, the scenario (with where each value came from) and the reference curves.

:class:`InputSections` is a part of :class:`assessment.report.run_report.RunReport`: its methods read the report's
run folder and values (``f``, ``scenario_file``, ``file_cell``, ``cell``, ``v``, ...); :func:`value_origin` says
where a scenario value came from (also for the constant groups, ``assessment.report.provenance_sections``).
"""
from __future__ import annotations

from pathlib import Path

from assessment.report.annotations import (
    ASSUMPTION_FLAG, default_of, field_info, flag_legend, lookup, read_notes, same_value,
)
from assessment.report.page import badge, definition_list, esc, format_value, section, table
from assessment.report.record_paths import (
    SCENARIO_GROUPS, SCENARIO_HEADER, VEHICLE_HEADER, field_rows, key_path, keys_of, read_mapping, record_class,
)

FLAG_WORDS = {ASSUMPTION_FLAG: "assumption"}
"""Label -> word; any other label names a source (the vehicle file's ``source`` text says which)."""


class InputSections:
    """The vehicle, aerodynamics, scenario and reference-curve sections of a run's report."""

    def _label_cell(self, notes: dict, rel: str, value, file_data, file_ok: bool) -> tuple:
        """(label HTML, note HTML) of one vehicle value from the file's comments."""
        if not file_ok:
            return badge("unknown: file gone", "warn"), ""
        keys = keys_of(rel)
        found, now = lookup(file_data, keys)
        note = notes.get(rel)
        item_notes = [notes.get(f"{rel}[{i}]") for i in range(len(value))] if isinstance(value, list) else []
        comment = ""
        if note and note.comment and not note.inherited_from:
            comment = esc(note.comment)
        elif note and note.inherited_from:
            parent = notes.get(note.inherited_from)
            comment = (f'<span class="note">label of <code>{esc(note.inherited_from)}</code>: '
                       f"{esc(parent.comment if parent else '')}</span>")
        if found and not same_value(now, value):
            comment += f' {badge("file now: " + format_value(now), "warn")}'
        if not found:
            return badge("not in the file: tool default", "info"), comment
        if item_notes and all(n and n.flags for n in item_notes) and len({n.flags for n in item_notes}) > 1:
            return " ".join(f"[{i}] " + _flag_badges(n.flags) for i, n in enumerate(item_notes)), comment
        if note and note.flags:
            return _flag_badges(note.flags), comment
        return badge("not labelled", "info"), comment

    def vehicle_section(self) -> str:
        f = self.f
        data = f.vehicle
        name = f.inputs.get("vehicle_file", "")
        file_ok = bool(name) and Path(name).is_file()
        notes = read_notes(name) if file_ok else {}
        file_data = read_mapping(name) if file_ok else {}
        legend = flag_legend(file_data.get("source", "") if file_ok else data.get("source", ""))
        head = [("file", self.file_cell("vehicle_file", "vehicle"))]
        head += [(k, self.cell(data[k], f"vehicle.{k}")) for k in VEHICLE_HEADER if k in data]
        body = [definition_list(head)]
        if file_ok:
            body.append("<p>Labels and comments are read from the vehicle file named above: "
                        + " ".join(f"{badge('[' + k + ']', _flag_kind(k))} {esc(v)}" for k, v in legend.items())
                        + ("" if legend else "no label legend in its <code>source</code>.") + "</p>")
        else:
            state = self.file_state("vehicle", name)[1]
            body.append('<ul class="warnings"><li class="warn">The vehicle file named in inputs.yaml is '
                        f"{esc(state.replace('no longer exists', 'gone'))}: the values below are the run's "
                        "(inputs.yaml); their labels [A] / [G] cannot be read (they are comments in the "
                        "file).</li></ul>")
        counts = self.vehicle_counts
        rows = []
        cls = record_class("vehicle")
        for keys, value in field_rows({k: v for k, v in data.items() if k not in VEHICLE_HEADER}):
            rel, path = key_path(keys), "vehicle." + key_path(keys)
            unit, meaning = field_info(cls, keys)
            label, comment = self._label_cell(notes, rel, value, file_data, file_ok)
            in_file = lookup(file_data, keys)[0]
            for i in range(len(value)) if isinstance(value, list) and value else [None]:
                counts[_leaf_label(notes, rel, i, in_file, file_ok)] += 1
            rows.append([f'<code class="path">{esc(rel)}</code>', self.cell(value, path), esc(unit), esc(meaning),
                         label, comment])
        summary = ", ".join(f"{n} {k}" for k, n in sorted(counts.items()))
        body.append(f"<p>Values: {esc(summary)}.</p>")
        body.append(table(["parameter", "value", "unit", "meaning", "label", "comment in the file"], rows,
                          cls="num", caption="Vehicle data as the run used it (inputs.yaml)",
                          widths=(21, 12, 7, 23, 15, 22)))
        return section("vehicle", "Inputs: vehicle", "".join(body))

    def aerodynamics_section(self) -> str:
        data = self.f.aerodynamics
        yaw = data.get("yaw_angle_deg") or []
        columns = [k for k, v in data.items() if k != "yaw_angle_deg" and isinstance(v, list) and len(v) == len(yaw)]
        head = [("file", self.file_cell("aerodynamics_file", "aerodynamics"))]
        for k, v in data.items():
            if k in columns or k == "yaw_angle_deg":
                continue
            shown = self.cell(v, f"aerodynamics.{k}")
            if k == "illustrative" and v is True:
                shown += " " + badge("illustrative: not measured", "warn")
            head.append((k, shown))
        cls = record_class("aerodynamics")
        rows = [[self.v(y, f"aerodynamics.yaw_angle_deg[{i}]")] + [self.v(data[c][i], f"aerodynamics.{c}[{i}]")
                                                                    for c in columns] for i, y in enumerate(yaw)]
        units = {c: field_info(cls, [c])[0] for c in ["yaw_angle_deg", *columns]}
        body = definition_list(head) + table([f"yaw angle [{units['yaw_angle_deg'] or 'deg'}]"] + columns, rows,
                                             cls="num", caption="Aerodynamic coefficients over the yaw angle")
        return section("aerodynamics", "Inputs: aerodynamic coefficients", body)

    def scenario_section(self) -> str:
        data = self.f.scenario
        name = self.f.inputs.get("scenario_file", "")
        file_data, file_ok, changed = self.scenario_file
        notes = read_notes(name) if file_ok else {}
        head = [("file", self.file_cell("scenario_file", "scenario"))]
        for k in SCENARIO_HEADER:
            if k not in data:
                continue
            shown = self.cell(data[k], f"scenario.{k}")
            if k in ("standard_edition", "reference_curve_source") and not data[k]:
                shown += " " + badge("not declared", "warn")
            head.append((k, shown))
        rows = []
        cls = record_class("scenario")
        for keys, value in field_rows({k: v for k, v in data.items() if k not in SCENARIO_HEADER + SCENARIO_GROUPS}):
            unit, meaning = field_info(cls, keys)
            path = key_path(keys)
            note = notes.get(path)
            rows.append([f'<code class="path">{esc(path)}</code>', self.cell(value, "scenario." + path),
                         esc(unit), esc(meaning), value_origin(keys, value, file_data, file_ok, changed),
                         esc(note.comment) if note and note.comment else ""])
        body = (definition_list(head) + "<p>Origin: <em>scenario file</em> (as written there), <em>tool default</em> "
                "(not in the file: the record's default), <em>command line</em> (an option of the run changed it).</p>"
                + table(["parameter", "value", "unit", "meaning", "origin", "comment in the file"], rows, cls="num",
                        caption="What was computed, the search and the solver (inputs.yaml)",
                        widths=(21, 13, 7, 32, 13, 14)))
        return section("scenario", "Inputs: scenario", body)

    def reference_section(self) -> str:
        curves = self.f.inputs.get("reference_curves") or []
        if not curves:
            return section("reference-curves", "Inputs: reference curves", "<p>The run had no reference curve.</p>")
        body = []
        for i, data in enumerate(curves):
            role = f"reference_{i}"
            head = [("file", self.file_cell(f"reference_files[{i}]", role))]
            for k, v in data.items():
                if k in ("train_speed_kmh", "wind_speed_ms"):
                    continue
                shown = self.cell(v, f"reference_curves[{i}].{k}")
                if k == "illustrative":
                    shown += " " + (badge("illustrative: NOT the TSI values", "warn") if v else
                                    badge("not marked illustrative by its file", "info"))
                head.append((k, shown))
            speeds, winds = data.get("train_speed_kmh") or [], data.get("wind_speed_ms") or []
            rows = [[self.v(s, f"reference_curves[{i}].train_speed_kmh[{j}]"),
                     self.v(winds[j], f"reference_curves[{i}].wind_speed_ms[{j}]") if j < len(winds) else ""]
                    for j, s in enumerate(speeds)]
            body.append(f"<h3>{esc(data.get('name', f'curve {i}'))}</h3>" + definition_list(head)
                        + table(["train speed [km/h]", "reference wind speed [m/s]"], rows, cls="num"))
        return section("reference-curves", "Inputs: reference curves", "".join(body))


def value_origin(keys, value, file_data, file_ok: bool, changed: bool) -> str:
    """Where a scenario value came from, as a badge: the scenario file, the tool default, the command line (or the
    file changed since the run, or it is gone)."""
    if not file_ok:
        return badge("unknown: file gone", "warn")
    found, in_file = lookup(file_data, keys)
    if found and same_value(in_file, value):
        return badge("scenario file", "source")
    if found:
        why = "the file changed since the run" if changed else "command line"
        return badge(f"{why} (file: {format_value(in_file)})", "warn")
    has_default, default = default_of(record_class("scenario"), keys)
    if has_default and same_value(default, value):
        return badge("tool default", "assumption")
    return badge("command line", "warn")


def _flag_kind(flag: str) -> str:
    return "assumption" if flag == ASSUMPTION_FLAG else "source"


def _flag_word(flag: str) -> str:
    return f"[{flag}] {FLAG_WORDS.get(flag, 'source')}"


def _leaf_label(notes: dict, rel: str, index, in_file: bool, file_ok: bool) -> str:
    """What one value (or list item) is labelled: assumption, [G], ..., not labelled, tool default, unknown."""
    if not file_ok:
        return "unknown (file gone)"
    if not in_file:
        return "tool default (not in the file)"
    note = (notes.get(f"{rel}[{index}]") if index is not None else None) or notes.get(rel)
    flags = set(note.flags) if note else set()
    if len(flags) == 1:
        return _flag_word(flags.pop())
    return "mixed labels" if flags else "not labelled"


def _flag_badges(flags) -> str:
    return " ".join(badge(f"[{f}] {FLAG_WORDS.get(f, 'source')}", _flag_kind(f)) for f in dict.fromkeys(flags))
