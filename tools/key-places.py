#!/usr/bin/env python3
"""How many places of scenario/'s non-test code write each scenario key (issue 24).

A key's places: its declaration in raw.rs (a raw struct's field, or a `section!` entry, which
gives the resolved struct too), its resolved struct's field in model.rs, the validation
functions of its table (validate.rs, validate/*.rs) and its table's `to_raw` function
(resolve.rs) or its section's `finish_keys` there -- each counted once where the key's name (a resolved field may drop `_deg` or
add `rubble_`) appears in code, comments left out. Usage: tools/key-places.py [SCENARIO_DIR]
(default crates/icedem/src/scenario); `--keys` lists every key with its places.
"""
import re, sys, os, collections

d = next((a for a in sys.argv[1:] if not a.startswith('--')), 'crates/icedem/src/scenario')
def read(name):
    p = os.path.join(d, name)
    if not os.path.exists(p):
        return ''
    s = open(p).read()
    s = re.split(r'#\[cfg\(test\)\]\s*mod tests', s)[0]
    return '\n'.join(l for l in s.split('\n') if not l.strip().startswith('//'))

raw, model, resolve = read('raw.rs'), read('model.rs'), read('resolve.rs')
validate = read('validate.rs')
brash, composite = read('validate/brash.rs'), read('validate/composite.rs')

def block(src, head):
    """The text of the `{...}` after the first match of the regex `head` ('' if none)."""
    m = re.search(head, src)
    if not m:
        return ''
    i = src.index('{', m.end() - 1 if src[m.end() - 1] == '{' else m.end())
    depth = 0
    for j in range(i, len(src)):
        depth += {'{': 1, '}': -1}.get(src[j], 0)
        if depth == 0:
            return src[m.start():j + 1]
    return src[m.start():]

def fns(src, names):
    return '\n'.join(block(src, r'\bfn %s\b[^{;]*\{' % n) for n in names)
def impls(names):
    """The `impl Name { ... }` blocks of resolve.rs (a section's `finish_keys`)."""
    return '\n'.join(block(resolve, r'impl %s \{' % n) for n in names)
def structs(names):
    """The resolved types written by hand (in model.rs, or beside their section in raw.rs: a
    section's own resolved struct is its declaration, not another place)."""
    return '\n'.join(block(src, r'pub (struct|enum) %s\b[^{;]*\{' % n)
                     for n in names for src in (model, raw))

# Table: (raw struct, model structs, validation code, to_raw code).
T = [
    ('RawScenario', ['Scenario'], fns(validate, ['validate']), fns(resolve, ['to_raw'])),
    ('RawIce', ['Ice'], fns(validate, ['ice_section', 'physical_properties', 'given_strengths']), fns(resolve, ['to_raw']) + impls(['Ice'])),
    ('RawBrash', ['BrashField', 'Bounded'], brash, fns(resolve, ['raw_brash']) + impls(['BrashField'])),
    ('RawLevelIce', ['LevelIce'], fns(validate, ['level']), fns(resolve, ['raw_level'])),
    ('RawFloes', ['FloeField', 'FloeShapes', 'Normal'],
     fns(validate, ['floes', 'floe_keys_match_kind', 'need_floe_key', 'floe_area', 'check_floe_thickness',
                    'polygon_floes', 'random_floes', 'check_floe_size_mean'])
     + block(validate, r'const FLOE_KIND_KEYS[^=]*= &\[') , fns(resolve, ['raw_floes']) + impls(['FloeField'])),
    ('RawRidge', ['Ridge'], fns(validate, ['ridge', 'embedded']), fns(resolve, ['raw_ridge'])),
    ('RawWater', ['Water'], fns(validate, ['water']), fns(resolve, ['to_raw'])),
    ('RawWave', ['Wave'], fns(validate, ['wave']), fns(resolve, ['raw_wave']) + impls(['Wave'])),
    ('RawStructure', ['Structure', 'Shape'],
     fns(validate, ['structure', 'shape', 'segments', 'legs_of', 'mesh_file', 'widest_diameter', 'cone_geometry']),
     fns(resolve, ['raw_structure', 'raw_shape'])),
    ('RawPart', ['Part', 'Shape'], composite + fns(validate, ['shape', 'mesh_file', 'cone_geometry']),
     fns(resolve, ['raw_part', 'raw_shape'])),
    ('RawDynamics', ['Dynamics'], fns(validate, ['dynamics']), fns(resolve, ['raw_dynamics'])),
    ('RawPanels', [], fns(validate, ['panels']), fns(resolve, ['raw_panels'])),
    ('RawElement', ['Element', 'Crushing'], fns(validate, ['element']), fns(resolve, ['raw_element']) + impls(['Element'])),
    ('RawRun', ['Run'], fns(validate, ['run']), fns(resolve, ['raw_run'])),
]

def table_keys(b):
    return [k for k, t in re.findall(r'^\s*(\w+): ([^\n]*?),?$', b, re.M)]

def structure_keys(name):
    """The keys of `RawStructure` or `RawPart` from their `structure_tables!` declaration."""
    b = block(raw, r'structure_tables! \{')
    groups = {g: table_keys(block(b, r'\n    %s \{' % g)) for g in
              ('friction', 'legs', 'motion', 'name', 'turn', 'composite')}
    kinds = [table_keys(block(b[m.end():], r'part_doc\s*\{'))
             for m in re.finditer(r'\bkind \w+ (turned|placed)', b)]
    kind = [k for ks in kinds for k in ks]
    if name == 'RawStructure':
        return ['position'] + kind + groups['friction'] + groups['legs'] + groups['motion'] + groups['composite']
    return groups['name'] + ['position'] + groups['turn'] + kind

def raw_keys(name):
    """The keys of a raw table, from its struct (or enum of variants), its `section!` or the
    `structure_tables!`."""
    b = block(raw, r'pub (struct|enum) %s\b[^{;]*\{' % name)
    if name in ('RawStructure', 'RawPart') and not b:
        keys = [(k, 'Raw' if k in ('dynamics', 'panels', 'parts') else '') for k in structure_keys(name)]
    elif b:
        keys = re.findall(r'^\s*(?:pub )?(\w+): ([^\n]*?),?$', b, re.M)
    else:
        m = re.search(r'\braw %s;' % name, raw)
        b = ''
        if m:
            start = raw.rindex('section! {', 0, m.start())
            b = block(raw[start:], r'section! \{')
            b = b[b.index('model '):]
        keys = [(k, t) for k, t in re.findall(
            r'^\s*(?:code(?:\(to_raw\))? |degrees )?(\w+)(?::| =>) ([^\n]*?),?$', b, re.M)]
        keys = [(k, t) for k, t in keys if not re.match(r'^\s*derived ', t)]
        derived = set(re.findall(r'^\s*derived (\w+):', b, re.M))
        keys = [(k, t) for k, t in keys if k not in derived]
    out = []
    for k, t in keys:
        if k in ('pub', 'model') or 'Raw' in t or k in [x for x, _ in out]:
            continue
        out.append((k, t))
    return [k for k, _ in out]

def has(text, key):
    base = key[:-4] if key.endswith('_deg') else key
    return re.search(r'\b(%s|%s|rubble_%s)\b' % (key, base, base), text) is not None

dist = collections.Counter()
rows = []
for rawname, models, val, res in T:
    m = structs(models)
    declared_once = re.search(r'raw %s;' % rawname, raw) is not None
    for k in raw_keys(rawname):
        places = ['raw']
        if m and has(m, k):
            places.append('model')
        if has(val, k):
            places.append('validate')
        if has(res, k):
            places.append('resolve')
        dist[len(places)] += 1
        rows.append((rawname, k, places, declared_once))
if '--keys' in sys.argv:
    for r, k, p, once in rows:
        print(f'{r:13} {k:36} {len(p)} {"+".join(p)}{"  (section!)" if once else ""}')
print(f'{len(rows)} keys; ' + ', '.join(f'in {n} place{"s" if n > 1 else ""}: {dist[n]}' for n in sorted(dist)))
print(f'keys declared by section!: {sum(1 for r in rows if r[3])}')
