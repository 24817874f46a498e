// Manual check: Signal K's own NMEA 0183 parser reading headingd's NMEA TCP
// output. Not part of `cargo test` (it needs node and an npm package).
//
//   mkdir /tmp/sk && cd /tmp/sk && npm install @signalk/nmea0183-signalk
//   headingd run --device /tmp/imu0 --socket /tmp/h.sock --lat 45.75 --lon 126.63 \
//       --nmea-tcp 127.0.0.1:10110 &
//   headingd sim --link /tmp/imu0 --speed 20 --scenario tumble &
//   NODE_PATH=/tmp/sk/node_modules node tests/manual/signalk_nmea.js 127.0.0.1 10110 3000
//
// Prints the first Signal K values of each heading sentence, then how many
// sentences were read, how many the parser refused, and the paths it set.
const Parser = require('@signalk/nmea0183-signalk')
const net = require('net')

const [host, port, want] = [process.argv[2], +process.argv[3], +process.argv[4]]
const parser = new Parser()
const seen = {}
let buf = ''
let count = 0
let errors = 0

net.connect(port, host).on('data', (d) => {
  buf += d.toString()
  let i
  while ((i = buf.indexOf('\r\n')) >= 0) {
    const line = buf.slice(0, i)
    buf = buf.slice(i + 2)
    try {
      const delta = parser.parse(line)
      for (const u of delta ? delta.updates : []) {
        for (const v of u.values) {
          seen[v.path] = (seen[v.path] || 0) + 1
          if (!/ROT|XDR/.test(line) && seen[v.path] <= 3) {
            console.log(line, '=>', v.path, v.value, `(${((v.value * 180) / Math.PI).toFixed(2)} deg)`)
          }
        }
      }
    } catch (e) {
      errors++
      console.log('REFUSED', line, e.message)
    }
    count++
    if (count >= want) {
      console.log('sentences', count, 'refused', errors, 'paths', JSON.stringify(seen))
      process.exit(errors === 0 ? 0 : 1)
    }
  }
})
