# ruff: noqa: E501  (the glyph table's rows are as long as the glyphs)
"""A single-stroke vector font, so text can be drawn as line segments in a role's colour.

viser's labels are black on white and positioned like scene nodes (their pose is applied in the
same browser frame as the message that moves it), while line geometry lands one frame later.
Text drawn as line segments travels with the lines it annotates, in one message, and takes any
colour: the board draws role names and robot numbers this way.

Glyph data: the Hershey Roman Simplex font (ASCII 32-127, James Hurt's ``.jhf`` format, as
``futural`` in the MIT-licensed Hershey-Fonts package).

* The Hershey Fonts were originally created by Dr. A. V. Hershey while working at the
  U. S. National Bureau of Standards.
* The format of the Font data in this distribution was originally created by James Hurt,
  Cognition, Inc., 900 Technology Park Drive, Billerica, MA 01821.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from typing import Literal

Point = tuple[float, float]
Segment = tuple[Point, Point]
Anchor = Literal["center", "left", "right", "top", "bottom"]

CAP_TOP = -12
"""Hershey y of the top of the capitals (y grows downwards in the data)."""
BASELINE = 9
CAP_HEIGHT = BASELINE - CAP_TOP
"""21 font units."""

_DATA = r"""
12345  1JZ
12345  9MWRFRT RRYQZR[SZRY
12345  6JZNFNM RVFVM
12345 12H]SBLb RYBRb RLOZO RKUYU
12345 27H\PBP_ RTBT_ RYIWGTFPFMGKIKKLMMNOOUQWRXSYUYXWZT[P[MZKX
12345 32F^[FI[ RNFPHPJOLMMKMIKIIJGLFNFPGSHVHYG[F RWTUUTWTYV[X[ZZ[X[VYTWT
12345 35E_\O\N[MZMYNXPVUTXRZP[L[JZIYHWHUISJRQNRMSKSIRGPFNGMIMKNNPQUXWZY[[[\Z\Y
12345  8MWRHQGRFSGSIRKQL
12345 11KYVBTDRGPKOPOTPYR]T`Vb
12345 11KYNBPDRGTKUPUTTYR]P`Nb
12345  9JZRLRX RMOWU RWOMU
12345  6E_RIR[ RIR[R
12345  8NVSWRXQWRVSWSYQ[
12345  3E_IR[R
12345  6NVRVQWRXSWRV
12345  3G][BIb
12345 18H\QFNGLJKOKRLWNZQ[S[VZXWYRYOXJVGSFQF
12345  5H\NJPISFS[
12345 15H\LKLJMHNGPFTFVGWHXJXLWNUQK[Y[
12345 16H\MFXFRNUNWOXPYSYUXXVZS[P[MZLYKW
12345  7H\UFKTZT RUFU[
12345 18H\WFMFLOMNPMSMVNXPYSYUXXVZS[P[MZLYKW
12345 24H\XIWGTFRFOGMJLOLTMXOZR[S[VZXXYUYTXQVOSNRNOOMQLT
12345  6H\YFO[ RKFYF
12345 30H\PFMGLILKMMONSOVPXRYTYWXYWZT[P[MZLYKWKTLRNPQOUNWMXKXIWGTFPF
12345 24H\XMWPURRSQSNRLPKMKLLINGQFRFUGWIXMXRWWUZR[P[MZLX
12345 12NVROQPRQSPRO RRVQWRXSWRV
12345 14NVROQPRQSPRO RSWRXQWRVSWSYQ[
12345  4F^ZIJRZ[
12345  6E_IO[O RIU[U
12345  4F^JIZRJ[
12345 21I[LKLJMHNGPFTFVGWHXJXLWNVORQRT RRYQZR[SZRY
12345 56E`WNVLTKQKOLNMMPMSNUPVSVUUVS RQKOMNPNSOUPV RWKVSVUXVZV\T]Q]O\L[JYHWGTFQFNGLHJJILHOHRIUJWLYNZQ[T[WZYYZX RXKWSWUXV
12345  9I[RFJ[ RRFZ[ RMTWT
12345 24G\KFK[ RKFTFWGXHYJYLXNWOTP RKPTPWQXRYTYWXYWZT[K[
12345 19H]ZKYIWGUFQFOGMILKKNKSLVMXOZQ[U[WZYXZV
12345 16G\KFK[ RKFRFUGWIXKYNYSXVWXUZR[K[
12345 12H[LFL[ RLFYF RLPTP RL[Y[
12345  9HZLFL[ RLFYF RLPTP
12345 23H]ZKYIWGUFQFOGMILKKNKSLVMXOZQ[U[WZYXZVZS RUSZS
12345  9G]KFK[ RYFY[ RKPYP
12345  3NVRFR[
12345 11JZVFVVUYTZR[P[NZMYLVLT
12345  9G\KFK[ RYFKT RPOY[
12345  6HYLFL[ RL[X[
12345 12F^JFJ[ RJFR[ RZFR[ RZFZ[
12345  9G]KFK[ RKFY[ RYFY[
12345 22G]PFNGLIKKJNJSKVLXNZP[T[VZXXYVZSZNYKXIVGTFPF
12345 14G\KFK[ RKFTFWGXHYJYMXOWPTQKQ
12345 25G]PFNGLIKKJNJSKVLXNZP[T[VZXXYVZSZNYKXIVGTFPF RSWY]
12345 17G\KFK[ RKFTFWGXHYJYLXNWOTPKP RRPY[
12345 21H\YIWGTFPFMGKIKKLMMNOOUQWRXSYUYXWZT[P[MZKX
12345  6JZRFR[ RKFYF
12345 11G]KFKULXNZQ[S[VZXXYUYF
12345  6I[JFR[ RZFR[
12345 12F^HFM[ RRFM[ RRFW[ R\FW[
12345  6H\KFY[ RYFK[
12345  7I[JFRPR[ RZFRP
12345  9H\YFK[ RKFYF RK[Y[
12345 12KYOBOb RPBPb ROBVB RObVb
12345  3KYKFY^
12345 12KYTBTb RUBUb RNBUB RNbUb
12345  6JZRDJR RRDZR
12345  3I[Ib[b
12345  8NVSKQMQORPSORNQO
12345 18I\XMX[ RXPVNTMQMONMPLSLUMXOZQ[T[VZXX
12345 18H[LFL[ RLPNNPMSMUNWPXSXUWXUZS[P[NZLX
12345 15I[XPVNTMQMONMPLSLUMXOZQ[T[VZXX
12345 18I\XFX[ RXPVNTMQMONMPLSLUMXOZQ[T[VZXX
12345 18I[LSXSXQWOVNTMQMONMPLSLUMXOZQ[T[VZXX
12345  9MYWFUFSGRJR[ ROMVM
12345 23I\XMX]W`VaTbQbOa RXPVNTMQMONMPLSLUMXOZQ[T[VZXX
12345 11I\MFM[ RMQPNRMUMWNXQX[
12345  9NVQFRGSFREQF RRMR[
12345 12MWRFSGTFSERF RSMS^RaPbNb
12345  9IZMFM[ RWMMW RQSX[
12345  3NVRFR[
12345 19CaGMG[ RGQJNLMOMQNRQR[ RRQUNWMZM\N]Q][
12345 11I\MMM[ RMQPNRMUMWNXQX[
12345 18I\QMONMPLSLUMXOZQ[T[VZXXYUYSXPVNTMQM
12345 18H[LMLb RLPNNPMSMUNWPXSXUWXUZS[P[NZLX
12345 18I\XMXb RXPVNTMQMONMPLSLUMXOZQ[T[VZXX
12345  9KXOMO[ ROSPPRNTMWM
12345 18J[XPWNTMQMNNMPNRPSUTWUXWXXWZT[Q[NZMX
12345  9MYRFRWSZU[W[ ROMVM
12345 11I\MMMWNZP[S[UZXW RXMX[
12345  6JZLMR[ RXMR[
12345 12G]JMN[ RRMN[ RRMV[ RZMV[
12345  6J[MMX[ RXMM[
12345 10JZLMR[ RXMR[P_NaLbKb
12345  9J[XMM[ RMMXM RM[X[
12345 40KYTBRCQDPFPHQJRKSMSOQQ RRCQEQGRISJTLTNSPORSTTVTXSZR[Q]Q_Ra RQSSUSWRYQZP\P^Q`RaTb
12345  3NVRBRb
12345 40KYPBRCSDTFTHSJRKQMQOSQ RRCSESGRIQJPLPNQPURQTPVPXQZR[S]S_Ra RSSQUQWRYSZT\T^S`RaPb
12345 24F^IUISJPLONOPPTSVTXTZS[Q RISJQLPNPPQTTVUXUZT[Q[O
12345 35JZJFJ[K[KFLFL[M[MFNFN[O[OFPFP[Q[QFRFR[S[SFTFT[U[UFVFV[W[WFXFX[Y[YFZFZ[
"""


@dataclass(frozen=True)
class Glyph:
    """One character: its advance and strokes in font units (y up, baseline at 0)."""

    left: int
    right: int
    strokes: tuple[tuple[Point, ...], ...]

    @property
    def advance(self) -> int:
        return self.right - self.left


def _parse(line: str) -> Glyph:
    count = int(line[5:8])
    body = line[8:]
    pairs = [body[i : i + 2] for i in range(0, 2 * count, 2)]
    left, right = ord(pairs[0][0]) - 82, ord(pairs[0][1]) - 82
    strokes: list[tuple[Point, ...]] = []
    current: list[Point] = []
    for p in pairs[1:]:
        if p == " R":
            if current:
                strokes.append(tuple(current))
            current = []
            continue
        x, y = ord(p[0]) - 82, ord(p[1]) - 82
        current.append((float(x - left), float(BASELINE - y)))
    if current:
        strokes.append(tuple(current))
    return Glyph(left, right, tuple(s for s in strokes if len(s) >= 2))


@cache
def glyphs() -> dict[str, Glyph]:
    """The font: printable ASCII character to glyph."""
    rows = [r for r in _DATA.strip("\n").split("\n") if r]
    return {chr(32 + i): _parse(row) for i, row in enumerate(rows)}


def _glyph(ch: str) -> Glyph:
    table = glyphs()
    return table.get(ch, table["?"])


def text_width(text: str, height: float, *, squeeze: float = 1.0) -> float:
    """Width of ``text`` drawn with capitals ``height`` tall (metres, or any unit)."""
    scale = height / CAP_HEIGHT
    return sum(_glyph(c).advance for c in text) * scale * squeeze


def text_segments(
    text: str,
    origin: Point,
    height: float,
    *,
    anchor: Anchor = "center",
    squeeze: float = 1.0,
) -> list[Segment]:
    """``text`` as line segments, capitals ``height`` tall, placed by ``anchor`` at ``origin``.

    ``anchor`` names the point of the text's box (capital height, not descenders) that lands on
    ``origin``: its centre, or the middle of its left, right, top or bottom edge. ``squeeze``
    narrows the letters (1 = the font's own width). Characters outside printable ASCII are drawn
    as ``?``.
    """
    scale = height / CAP_HEIGHT
    width = text_width(text, height, squeeze=squeeze)
    ox, oy = origin
    x0 = {"left": ox, "right": ox - width}.get(anchor, ox - width / 2)
    y0 = {"top": oy - height, "bottom": oy}.get(anchor, oy - height / 2)
    segs: list[Segment] = []
    pen = 0.0
    for ch in text:
        g = _glyph(ch)
        for stroke in g.strokes:
            pts = [(x0 + (pen + x * squeeze) * scale, y0 + y * scale) for x, y in stroke]
            segs.extend(itertools.pairwise(pts))
        pen += g.advance * squeeze
    return segs


def texts_segments(
    items: Sequence[tuple[str, Point]], height: float, *, anchor: Anchor = "center"
) -> list[Segment]:
    """Several texts at once (see :func:`text_segments`)."""
    out: list[Segment] = []
    for text, origin in items:
        out += text_segments(text, origin, height, anchor=anchor)
    return out
